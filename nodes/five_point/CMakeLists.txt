# five_point: relative colour-camera motion of keyframe pairs, up to scale.
rgbdflow_add_node(NAME five_point SOURCES five_point_node.cpp LIBS rgbdflow::payloads rgbdflow_sfm)
rgbdflow_add_node_test(SOURCES five_point_test.cpp LIBS rgbdflow_sfm_testing)
