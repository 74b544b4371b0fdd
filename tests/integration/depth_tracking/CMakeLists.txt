# The icp node on frames of the synthetic_rgbd node (both plugins, Harness).
if(TARGET rgbdflow_node_icp AND TARGET rgbdflow_node_synthetic_rgbd)
  rgbdflow_add_gtest(NAME integration_depth_tracking_test SOURCES depth_tracking_test.cpp
    LIBS rgbdflow::payloads LABELS integration)
  add_dependencies(integration_depth_tracking_test rgbdflow_node_icp rgbdflow_node_synthetic_rgbd)
endif()
