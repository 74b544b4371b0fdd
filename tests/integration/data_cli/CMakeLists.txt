# `rgbdflow eval` and `rgbdflow run` of the TUM example through the CLI: JSON, plot,
# exit codes.
rgbdflow_requires_nodes(tum_rgbd gt_pose trajectory_writer)
if(TARGET rgbdflow)
  rgbdflow_add_gtest(NAME data_cli_test SOURCES data_cli_test.cpp
    LIBS rgbdflow::payloads rgbdflow_io_test_util nlohmann_json::nlohmann_json)
  target_compile_definitions(data_cli_test PRIVATE RGBDFLOW_CLI="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(data_cli_test rgbdflow)
  add_dependencies(data_cli_test ${required_node_targets})
endif()
