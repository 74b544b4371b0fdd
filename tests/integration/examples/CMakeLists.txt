# Every example graph runs on a short sequence through the real plugins; the run's
# metrics must show bounded queues and, for the map, poses that were all paired.
rgbdflow_requires_nodes(ALL)
rgbdflow_add_gtest(NAME integration_examples_test SOURCES examples_test.cpp TIMEOUT 900 LABELS integration)
target_compile_definitions(integration_examples_test PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
add_dependencies(integration_examples_test ${required_node_targets})

# Every command in the header comments of examples/*.yaml, run as written (with a
# small frame count on the graph's synthetic_rgbd / tum_rgbd source).
if(TARGET rgbdflow)
  rgbdflow_add_gtest(NAME integration_example_headers_test SOURCES example_headers_test.cpp
    LIBS yaml-cpp TIMEOUT 900 LABELS integration)
  target_compile_definitions(integration_example_headers_test PRIVATE RGBDFLOW_BIN="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
  # Every plugin too (the dds extension among them: without it the monitors of a
  # publishing example wait for a publisher that never comes).
  add_dependencies(integration_example_headers_test rgbdflow ${required_node_targets})
endif()
