# trajectory_writer: sink writing poses as a TUM trajectory file.
rgbdflow_add_node(NAME trajectory_writer SOURCES trajectory_writer_node.cpp LIBS rgbdflow::payloads rgbdflow_io)
rgbdflow_add_node_test(SOURCES trajectory_writer_test.cpp LIBS rgbdflow_io rgbdflow_io_test_util)
