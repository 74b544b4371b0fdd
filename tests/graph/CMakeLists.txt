# Runtime tests: params, registry, loader, executor, harness, signals.

# YAML loader: every loader error with its message and place; valid graphs round-trip.
rgbdflow_add_gtest(NAME graph_loader_test SOURCES loader_test.cpp)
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
    target_link_libraries(rgbdflow_node_${type} PRIVATE rgbdflow_graph)
    list(APPEND cli_plugins rgbdflow_node_${type})
  endforeach()
  rgbdflow_add_gtest(NAME graph_cli_test SOURCES cli_test.cpp)
  target_compile_definitions(graph_cli_test PRIVATE RGBDFLOW_CLI="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_TEST_PLUGIN_DIR="${RGBDFLOW_TEST_PLUGIN_DIR}")
  add_dependencies(graph_cli_test rgbdflow ${cli_plugins})
endif()
