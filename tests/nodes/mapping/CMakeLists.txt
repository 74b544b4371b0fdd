# Mapping tests: Pauta scale, Besl registration, projective ICP, trajectory (algorithm
# tier) and the pauta / besl / icp / trajectory nodes through the harness.
rgbdflow_add_gtest(NAME mapping_pauta_test SOURCES pauta_test.cpp LIBS rgbdflow_pauta_algo)
rgbdflow_add_gtest(NAME mapping_besl_test SOURCES besl_test.cpp LIBS rgbdflow_besl_algo)
rgbdflow_add_gtest(NAME mapping_icp_test SOURCES icp_test.cpp LIBS rgbdflow_icp_algo)
rgbdflow_add_gtest(NAME mapping_tracker_test SOURCES tracker_test.cpp LIBS rgbdflow_icp_tracker)
find_package(TBB REQUIRED)
rgbdflow_add_gtest(NAME mapping_tracker_determinism_test SOURCES tracker_determinism_test.cpp
  LIBS rgbdflow_icp_tracker rgbdflow_io TBB::tbb)
rgbdflow_add_gtest(NAME mapping_trajectory_test SOURCES trajectory_test.cpp LIBS rgbdflow_trajectory_algo)
rgbdflow_add_gtest(NAME mapping_nodes_test SOURCES nodes_test.cpp
  LIBS rgbdflow::payloads rgbdflow_icp_algo)
foreach(t mapping_pauta_test mapping_besl_test mapping_icp_test mapping_tracker_test mapping_tracker_determinism_test mapping_trajectory_test mapping_nodes_test)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# The node test loads the plugins: build them first.
add_dependencies(mapping_nodes_test rgbdflow_node_icp rgbdflow_node_pauta rgbdflow_node_besl rgbdflow_node_trajectory)
