# ply_writer: sink writing point clouds and meshes as binary PLY.
rgbdflow_add_node(NAME ply_writer SOURCES ply_writer_node.cpp LIBS rgbdflow::payloads rgbdflow_io)
rgbdflow_add_node_test(SOURCES ply_writer_test.cpp LIBS rgbdflow_io rgbdflow_io_test_util)
