# pauta: global SFM-to-depth scale (eqs. 3-5) over a window of keyframe pairs.
rgbdflow_add_node(NAME pauta SOURCES pauta_node.cpp LIBS rgbdflow::payloads rgbdflow_scale)
rgbdflow_add_node_test(SOURCES pauta_test.cpp LIBS rgbdflow_rigid_testing)
