# The winner-take-all nodes together (synthetic_rgbd, sift, planes, wta_scorer,
# plane_odometry) through the real plugins.
rgbdflow_requires_nodes(synthetic_rgbd sift planes wta_scorer plane_odometry)
rgbdflow_add_gtest(NAME integration_wta_test SOURCES wta_pipeline_test.cpp
  LIBS rgbdflow::payloads rgbdflow_synthetic LABELS integration)
add_dependencies(integration_wta_test ${required_node_targets})
