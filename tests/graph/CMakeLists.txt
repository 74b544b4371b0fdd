# Runtime tests: params, registry, loader, executor, harness, signals.

# Real plugins for harness and loader tests, in their own directory so that
# `rgbdflow nodes` does not list them.
set(RGBDFLOW_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/rgbdflow-test)
foreach(p test_scale:scale_node test_bad_abi:bad_abi test_no_entry:no_entry)
  string(REPLACE ":" ";" parts ${p})
  list(GET parts 0 type)
  list(GET parts 1 file)
  add_library(rgbdflow_node_${type} MODULE plugins/${file}.cpp)
  set_target_properties(rgbdflow_node_${type} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${RGBDFLOW_TEST_PLUGIN_DIR})
  target_link_libraries(rgbdflow_node_${type} PRIVATE rgbdflow_node)
endforeach()

rgbdflow_add_gtest(NAME graph_runtime_test
  SOURCES executor_test.cpp harness_test.cpp test_nodes.cpp LIBS rgbdflow_summary)
target_compile_definitions(graph_runtime_test PRIVATE RGBDFLOW_TEST_PLUGIN_DIR="${RGBDFLOW_TEST_PLUGIN_DIR}")
add_dependencies(graph_runtime_test rgbdflow_node_test_scale rgbdflow_node_test_bad_abi rgbdflow_node_test_no_entry)

# Parameters bound to options structs (type, default, limits from the member; bind<O>()).
rgbdflow_add_gtest(NAME graph_params_test SOURCES params_test.cpp)

# YAML loader: every loader error with its message and place; valid graphs round-trip.
rgbdflow_add_gtest(NAME graph_loader_test SOURCES loader_test.cpp)
# Hostile input: alias bombs, odd names, integers past their C++ type, static
# parameter checks, truncated / foreign plugin files, unreadable search path entries.
rgbdflow_add_gtest(NAME graph_hostile_test SOURCES hostile_test.cpp)
target_compile_definitions(graph_hostile_test PRIVATE RGBDFLOW_TEST_PLUGIN_DIR="${RGBDFLOW_TEST_PLUGIN_DIR}"
  RGBDFLOW_BUILD_PLUGIN_DIR="${RGBDFLOW_BUILD_PLUGIN_DIR}")
add_dependencies(graph_hostile_test rgbdflow_node_test_scale rgbdflow_node_test_no_entry)
foreach(t rgbdflow_node_besl rgbdflow_node_image_writer rgbdflow_node_vdb_fusion)
  if(TARGET ${t})
    add_dependencies(graph_hostile_test ${t})
  endif()
endforeach()
# The CLI end to end: exit codes, `validate` on a broken file prints the line,
# `run` through real plugins (a counting source, a summing sink, a failing node).
if(TARGET rgbdflow)
  if(NOT RGBDFLOW_TEST_PLUGIN_DIR)
    set(RGBDFLOW_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/rgbdflow-test)
  endif()
  set(cli_plugins "")
  foreach(p test_count:1 test_sum_file:2 test_fail_at:3)
    string(REPLACE ":" ";" parts ${p})
    list(GET parts 0 type)
    list(GET parts 1 index)
    add_library(rgbdflow_node_${type} MODULE plugins/cli_nodes.cpp)
    set_target_properties(rgbdflow_node_${type} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${RGBDFLOW_TEST_PLUGIN_DIR})
    target_compile_definitions(rgbdflow_node_${type} PRIVATE RGBDFLOW_CLI_NODE=${index})
    target_link_libraries(rgbdflow_node_${type} PRIVATE rgbdflow_node)
    list(APPEND cli_plugins rgbdflow_node_${type})
  endforeach()
  rgbdflow_add_gtest(NAME graph_cli_test SOURCES cli_test.cpp LIBS rgbdflow_summary)
  target_compile_definitions(graph_cli_test PRIVATE RGBDFLOW_CLI="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_TEST_PLUGIN_DIR="${RGBDFLOW_TEST_PLUGIN_DIR}" RGBDFLOW_BUILD_PLUGIN_DIR="${RGBDFLOW_BUILD_PLUGIN_DIR}")
  add_dependencies(graph_cli_test rgbdflow ${cli_plugins})
  # Static parameter checks of real node types (skipped when these are not built).
  foreach(t rgbdflow_node_vdb_fusion rgbdflow_node_synthetic_rgbd rgbdflow_node_dds_subscribe rgbdflow_node_gt_pose
      rgbdflow_ext_dds)
    if(TARGET ${t})
      add_dependencies(graph_cli_test ${t})
    endif()
  endforeach()
endif()
# Plugins link the node SDK only, the harness the node host: neither needs
# librgbdflow_graph.so (NEEDED entries, followed through the libraries of this build).
add_test(NAME plugin_deps_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugin_deps_test.sh
  ${RGBDFLOW_BUILD_PLUGIN_DIR} ${CMAKE_LIBRARY_OUTPUT_DIRECTORY})
set_tests_properties(plugin_deps_test PROPERTIES TIMEOUT 60)
