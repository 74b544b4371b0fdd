# Whole-pipeline accuracy: runs examples/enhanced_rgbd_mapping.yaml with the real plugins.
if(TARGET rgbdflow_eval)
  add_executable(bench_mapping_accuracy accuracy_bench.cpp)
  target_link_libraries(bench_mapping_accuracy PRIVATE rgbdflow_graph rgbdflow::payloads rgbdflow_eval rgbdflow_io)
  target_compile_definitions(bench_mapping_accuracy PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
  if(TARGET rgbdflow_synthetic)  # tie-point errors against the exact synthetic surfaces
    target_link_libraries(bench_mapping_accuracy PRIVATE rgbdflow_synthetic)
    target_compile_definitions(bench_mapping_accuracy PRIVATE RGBDFLOW_HAVE_SYNTH=1)
  endif()
  # The peer (Open3D hybrid RGB-D odometry) in the same run; Open3D only in this .cpp.
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    target_link_libraries(bench_mapping_accuracy PRIVATE Open3D::Open3D)
    target_compile_definitions(bench_mapping_accuracy PRIVATE RGBDFLOW_HAVE_OPEN3D=1)
  else()
    message(STATUS "bench_mapping_accuracy: Open3D not found, the odometry peer is left out")
  endif()
  rgbdflow_set_warnings(bench_mapping_accuracy)
endif()
