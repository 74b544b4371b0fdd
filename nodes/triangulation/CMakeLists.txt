# triangulation: tie points of keyframe pairs in the SFM frame, paired with depth points.
rgbdflow_add_node(NAME triangulation SOURCES triangulation_node.cpp LIBS rgbdflow::payloads rgbdflow_sfm)
rgbdflow_add_node_test(SOURCES triangulation_test.cpp LIBS rgbdflow_sfm_testing)
