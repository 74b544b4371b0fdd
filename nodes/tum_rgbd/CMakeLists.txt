# tum_rgbd: source node reading TUM RGB-D directories (reader in rgbdflow_io).
rgbdflow_add_node(NAME tum_rgbd SOURCES tum_rgbd_node.cpp LIBS rgbdflow::payloads rgbdflow_io)
rgbdflow_add_node_test(SOURCES tum_rgbd_test.cpp LIBS rgbdflow_io_test_util)
