# keyframe_gate: colour keyframes chosen before detection from the depth motion.
rgbdflow_add_node(NAME keyframe_gate SOURCES keyframe_gate_node.cpp LIBS rgbdflow::payloads rgbdflow_features)
rgbdflow_add_node_test(SOURCES keyframe_gate_test.cpp LIBS rgbdflow_sfm_testing)
