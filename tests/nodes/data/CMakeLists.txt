# Tests of the data area: rgbdflow_io formats, TUM reader, eval, calibrate,
# and (when the runtime is built) the data nodes through the harness and graphs.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
rgbdflow_add_gtest(NAME data_eval_test SOURCES data_eval_test.cpp LIBS rgbdflow_eval rgbdflow_io)
target_compile_definitions(data_eval_test PRIVATE RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rgbdflow_add_gtest(NAME data_io_test SOURCES data_io_test.cpp LIBS rgbdflow_io opencv_imgcodecs)
rgbdflow_add_gtest(NAME data_atomic_test SOURCES data_atomic_test.cpp LIBS rgbdflow_io opencv_imgcodecs)
rgbdflow_add_gtest(NAME data_tum_reader_test SOURCES data_tum_reader_test.cpp LIBS rgbdflow_io opencv_imgcodecs)
if(TARGET rgbdflow_graph AND TARGET rgbdflow_node_tum_rgbd)
  rgbdflow_add_gtest(NAME data_nodes_test SOURCES data_nodes_test.cpp LIBS rgbdflow::payloads rgbdflow_io opencv_imgcodecs)
  add_dependencies(data_nodes_test rgbdflow_node_tum_rgbd rgbdflow_node_gt_pose rgbdflow_node_trajectory_writer
    rgbdflow_node_ply_writer rgbdflow_node_image_writer rgbdflow_node_report_writer)
endif()
if(TARGET rgbdflow_calib)
  rgbdflow_add_gtest(NAME data_calibrate_test SOURCES data_calibrate_test.cpp
    LIBS rgbdflow_calib rgbdflow_io opencv_imgproc opencv_imgcodecs)
endif()
if(TARGET rgbdflow_graph AND TARGET rgbdflow_node_synthetic_rgbd AND TARGET rgbdflow_node_tum_rgbd)
  rgbdflow_add_gtest(NAME data_graph_test SOURCES data_graph_test.cpp LIBS rgbdflow::payloads rgbdflow_eval rgbdflow_io)
  target_compile_definitions(data_graph_test PRIVATE RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(data_graph_test rgbdflow_node_synthetic_rgbd rgbdflow_node_tum_rgbd rgbdflow_node_gt_pose
    rgbdflow_node_trajectory_writer)
endif()
if(TARGET rgbdflow AND TARGET rgbdflow_node_tum_rgbd)
  rgbdflow_add_gtest(NAME data_cli_test SOURCES data_cli_test.cpp LIBS rgbdflow::payloads opencv_imgcodecs nlohmann_json::nlohmann_json)
  target_compile_definitions(data_cli_test PRIVATE RGBDFLOW_CLI="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(data_cli_test rgbdflow rgbdflow_node_tum_rgbd rgbdflow_node_gt_pose rgbdflow_node_trajectory_writer)
endif()
