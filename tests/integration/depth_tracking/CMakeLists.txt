# The icp node on frames of the synthetic_rgbd node (both plugins, Harness).
rgbdflow_requires_nodes(icp synthetic_rgbd)
rgbdflow_add_gtest(NAME integration_depth_tracking_test SOURCES depth_tracking_test.cpp
  LIBS rgbdflow::payloads LABELS integration)
add_dependencies(integration_depth_tracking_test ${required_node_targets})
