# The winner-take-all accuracy benchmark (Chamfer / ATE).
if(TARGET rgbdflow_tsdf AND TARGET rgbdflow_features)
  add_executable(wta_accuracy_bench wta_accuracy_bench.cpp)
  target_link_libraries(wta_accuracy_bench PRIVATE rgbdflow_planes rgbdflow_quality rgbdflow_synthetic
    rgbdflow_tsdf rgbdflow_features)
  rgbdflow_set_warnings(wta_accuracy_bench)
else()
  message(STATUS "wta: vdb_fusion or sift not in the build, wta_accuracy_bench not built")
endif()
