# dense_stereo: plane-sweep stereo between posed keyframes (algo/stereo).
rgbdflow_add_node(NAME dense_stereo SOURCES dense_stereo_node.cpp LIBS rgbdflow::payloads rgbdflow_stereo)
rgbdflow_add_node_test(SOURCES dense_stereo_test.cpp LIBS rgbdflow_synthetic rgbdflow_features)
