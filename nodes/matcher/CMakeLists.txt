# matcher: descriptor matching against the keyframe and keyframe selection.
rgbdflow_add_node(NAME matcher SOURCES matcher_node.cpp LIBS rgbdflow::payloads rgbdflow_features)
rgbdflow_add_node_test(SOURCES matcher_test.cpp LIBS rgbdflow_features rgbdflow_sfm_testing)
