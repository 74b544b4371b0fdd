# Mapping tests: projective ICP and the depth tracker (algorithm tier) and the icp node
# through the harness.
rgbdflow_add_gtest(NAME mapping_icp_test SOURCES icp_test.cpp LIBS rgbdflow_icp_algo)
rgbdflow_add_gtest(NAME mapping_tracker_test SOURCES tracker_test.cpp LIBS rgbdflow_icp_tracker)
find_package(TBB REQUIRED)
rgbdflow_add_gtest(NAME mapping_tracker_determinism_test SOURCES tracker_determinism_test.cpp
  LIBS rgbdflow_icp_tracker rgbdflow_io TBB::tbb)
rgbdflow_add_gtest(NAME mapping_nodes_test SOURCES nodes_test.cpp
  LIBS rgbdflow::payloads rgbdflow_icp_algo)
foreach(t mapping_icp_test mapping_tracker_test mapping_tracker_determinism_test mapping_nodes_test)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# The node test loads the plugin: build it first.
add_dependencies(mapping_nodes_test rgbdflow_node_icp)
