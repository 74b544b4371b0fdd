# gt_pose: the ground-truth pose carried by each RgbdFrame, as a PoseStamped.
rgbdflow_add_node(NAME gt_pose SOURCES gt_pose_node.cpp LIBS rgbdflow::payloads)
rgbdflow_add_node_test(SOURCES gt_pose_test.cpp)
