# image_writer: sink writing one PNG per Image message (PNG files in rgbdflow_io).
rgbdflow_add_node(NAME image_writer SOURCES image_writer_node.cpp LIBS rgbdflow::payloads rgbdflow_io)
rgbdflow_add_node_test(SOURCES image_writer_test.cpp LIBS rgbdflow_io_test_util)
