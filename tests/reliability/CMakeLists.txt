# Reliability suite (run by tools/check with the rest of ctest): live mode with a
# slow consumer, fault injection on the real CLI (full disk, unwritable --out,
# SIGINT at random points, a killed DDS subscriber).
if(NOT TARGET rgbdflow_graph)
  return()
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)

rgbdflow_have_nodes(live_ok reliability_live_test synthetic_rgbd tum_rgbd)
if(live_ok)
  rgbdflow_add_gtest(NAME reliability_live_test SOURCES live_mode_test.cpp LIBS rgbdflow::payloads TIMEOUT 120)
  add_dependencies(reliability_live_test rgbdflow_node_synthetic_rgbd rgbdflow_node_tum_rgbd)
endif()

rgbdflow_have_nodes(fault_ok reliability_fault_test synthetic_rgbd gt_pose trajectory_writer vdb_fusion ply_writer)
if(TARGET rgbdflow AND fault_ok)
  rgbdflow_add_gtest(NAME reliability_fault_test SOURCES fault_test.cpp
    LIBS rgbdflow_io rgbdflow_tsdf opencv_imgcodecs TIMEOUT 300)
  # test_count (tests/graph/plugins) marks the moment the graph runs.
  target_compile_definitions(reliability_fault_test PRIVATE RGBDFLOW_CLI="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/lib/rgbdflow-test")
  add_dependencies(reliability_fault_test rgbdflow rgbdflow_node_synthetic_rgbd rgbdflow_node_gt_pose
    rgbdflow_node_trajectory_writer rgbdflow_node_vdb_fusion rgbdflow_node_ply_writer rgbdflow_node_test_count)
endif()

rgbdflow_have_nodes(dds_ok reliability_dds_test synthetic_rgbd gt_pose trajectory_writer)
if(TARGET rgbdflow AND TARGET rgbdflow_ext_dds AND TARGET rgbdflow_node_dds_subscribe AND dds_ok)
  rgbdflow_add_gtest(NAME reliability_dds_test SOURCES dds_fault_test.cpp LABELS dds TIMEOUT 180)
  target_compile_definitions(reliability_dds_test PRIVATE RGBDFLOW_CLI="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
  add_dependencies(reliability_dds_test rgbdflow rgbdflow_ext_dds rgbdflow_node_dds_subscribe
    rgbdflow_node_synthetic_rgbd rgbdflow_node_gt_pose rgbdflow_node_trajectory_writer)
endif()
