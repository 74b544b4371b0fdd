# Mapping tests: Pauta scale, Besl registration, trajectory (algorithm tier) and the
# pauta / besl / trajectory nodes through the harness.
rgbdflow_add_gtest(NAME mapping_pauta_test SOURCES pauta_test.cpp LIBS rgbdflow_pauta_algo)
rgbdflow_add_gtest(NAME mapping_besl_test SOURCES besl_test.cpp LIBS rgbdflow_besl_algo)
rgbdflow_add_gtest(NAME mapping_trajectory_test SOURCES trajectory_test.cpp LIBS rgbdflow_trajectory_algo)
rgbdflow_add_gtest(NAME mapping_nodes_test SOURCES nodes_test.cpp LIBS rgbdflow::payloads rgbdflow::types)
foreach(t mapping_pauta_test mapping_besl_test mapping_trajectory_test mapping_nodes_test)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# box_scene.hpp (its pose()) is the depth_tracking tests' scene helper.
target_include_directories(mapping_nodes_test PRIVATE ${PROJECT_SOURCE_DIR}/algo/depth_tracking/tests)
# The node test loads the plugins: build them first.
add_dependencies(mapping_nodes_test rgbdflow_node_pauta rgbdflow_node_besl rgbdflow_node_trajectory)
