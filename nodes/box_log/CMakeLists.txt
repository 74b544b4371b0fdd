# box_log: sink writing box measurements (and bad-input statuses) as CSV and JSON.
find_package(nlohmann_json 3.11 REQUIRED)
rgbdflow_add_node(NAME box_log SOURCES box_log_node.cpp LIBS rgbdflow::payloads rgbdflow_io nlohmann_json::nlohmann_json)
rgbdflow_add_node_test(SOURCES box_log_test.cpp LIBS rgbdflow_io_test_util)
