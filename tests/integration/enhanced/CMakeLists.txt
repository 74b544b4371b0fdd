# The README's main job, examples/enhanced_rgbd_mapping.yaml, end to end on a short
# synthetic sequence through the real plugins.
rgbdflow_requires_nodes(synthetic_rgbd tum_rgbd icp sift matcher five_point triangulation pauta besl trajectory
  loop_closure trajectory_writer gt_pose ate report_writer ply_writer vdb_fusion)
rgbdflow_add_gtest(NAME integration_enhanced_mapping_test SOURCES enhanced_mapping_test.cpp TIMEOUT 600
  LABELS integration)
target_compile_definitions(integration_enhanced_mapping_test PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
add_dependencies(integration_enhanced_mapping_test ${required_node_targets})
# The same graph on kitchen-50 (skips without it), bit for bit with 1 and 2 threads.
rgbdflow_add_gtest(NAME integration_determinism_test SOURCES determinism_test.cpp LIBS rgbdflow::payloads TIMEOUT 900
  LABELS integration)
target_compile_definitions(integration_determinism_test PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
add_dependencies(integration_determinism_test ${required_node_targets})
