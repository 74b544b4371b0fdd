# icp: depth camera tracking (algo/depth_tracking).
rgbdflow_add_node(NAME icp SOURCES icp_node.cpp LIBS rgbdflow::payloads rgbdflow_depth_tracking)
rgbdflow_add_node_test(SOURCES icp_test.cpp)
if(TARGET icp_node_test)
  target_include_directories(icp_node_test PRIVATE ${PROJECT_SOURCE_DIR}/algo/depth_tracking/tests)
endif()
