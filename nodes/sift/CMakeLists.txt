# sift: SIFT keypoints + descriptors of the colour image (stateless).
rgbdflow_add_node(NAME sift SOURCES sift_node.cpp LIBS rgbdflow::payloads rgbdflow_features)
rgbdflow_add_node_test(SOURCES sift_test.cpp LIBS rgbdflow_sfm_testing)
