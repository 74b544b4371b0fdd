# The winner-take-all accuracy benchmark (Chamfer / ATE).
if(TARGET rgbdflow_vdb_algo AND TARGET rgbdflow_plane_points_algo AND TARGET rgbdflow_features)
  add_executable(wta_accuracy_bench wta_accuracy_bench.cpp)
  target_link_libraries(wta_accuracy_bench PRIVATE rgbdflow_planes_algo rgbdflow_wta_algo rgbdflow_synthetic
    rgbdflow_vdb_algo rgbdflow_plane_points_algo rgbdflow_features)
  rgbdflow_set_warnings(wta_accuracy_bench)
else()
  message(STATUS "wta: vdb_fusion, plane_odometry or sift not in the build, wta_accuracy_bench not built")
endif()
