# plane_odometry: camera motion from matched planes with a keypoint fallback (algorithm:
# algo/planes).
rgbdflow_add_node(NAME plane_odometry SOURCES plane_odometry_node.cpp LIBS rgbdflow::payloads rgbdflow_planes)
rgbdflow_add_node_test(SOURCES plane_odometry_test.cpp LIBS rgbdflow_planes rgbdflow_synthetic)
