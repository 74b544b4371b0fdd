# Box dimensioning: algorithm tests (synthetic production line, exact truth) and node
# tests through the real box_measure / box_log / synthetic_rgbd plugins.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_gtest(NAME box_algo_test SOURCES box_algo_test.cpp LIBS rgbdflow_box_algo rgbdflow_synthetic_algo)
rgbdflow_add_gtest(NAME box_nodes_test SOURCES box_nodes_test.cpp LIBS rgbdflow::types rgbdflow_synthetic_algo)
add_dependencies(box_nodes_test rgbdflow_node_box_measure rgbdflow_node_box_log rgbdflow_node_synthetic_rgbd)
