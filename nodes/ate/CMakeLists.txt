# ate: ATE of estimated trajectories against a reference at the end of a run.
rgbdflow_add_node(NAME ate SOURCES ate_node.cpp LIBS rgbdflow::payloads rgbdflow_eval)
rgbdflow_add_node_test(SOURCES ate_test.cpp)
