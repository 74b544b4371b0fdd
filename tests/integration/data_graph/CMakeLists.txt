# Graphs of the data nodes: synthetic_rgbd / tum_rgbd -> gt_pose -> trajectory_writer
# (zero error against the truth, kitchen-50's ground truth kept), and every example
# graph loads.
rgbdflow_add_gtest(NAME data_graph_test SOURCES data_graph_test.cpp
  LIBS rgbdflow::payloads rgbdflow_eval rgbdflow_io rgbdflow_io_test_util)
target_compile_definitions(data_graph_test PRIVATE RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(node synthetic_rgbd tum_rgbd gt_pose trajectory_writer)
  if(TARGET rgbdflow_node_${node})
    add_dependencies(data_graph_test rgbdflow_node_${node})
  endif()
endforeach()
