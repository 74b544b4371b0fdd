# report_writer: sink writing Report messages as <name>.json and <name>.md.
rgbdflow_add_node(NAME report_writer SOURCES report_writer_node.cpp LIBS rgbdflow::payloads rgbdflow_io)
rgbdflow_add_node_test(SOURCES report_writer_test.cpp LIBS rgbdflow_io_test_util)
