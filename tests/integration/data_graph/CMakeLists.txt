# Graphs of the data nodes: synthetic_rgbd / tum_rgbd -> gt_pose -> trajectory_writer
# (zero error against the truth, kitchen-50's ground truth kept), and every example
# graph loads (so every node type is needed).
rgbdflow_requires_nodes(ALL)
rgbdflow_add_gtest(NAME data_graph_test SOURCES data_graph_test.cpp
  LIBS rgbdflow::payloads rgbdflow_eval rgbdflow_io rgbdflow_io_test_util)
target_compile_definitions(data_graph_test PRIVATE RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(data_graph_test ${required_node_targets})
