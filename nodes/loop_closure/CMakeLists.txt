# loop_closure: metric loop closures between keyframes for the keyframe pose graph.
rgbdflow_add_node(NAME loop_closure SOURCES loop_closure_node.cpp LIBS rgbdflow::payloads rgbdflow_loop_closure)
rgbdflow_add_node_test(SOURCES loop_closure_test.cpp LIBS rgbdflow_loop_closure_testing)
