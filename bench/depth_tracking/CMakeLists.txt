# Depth tracking against its three references (frame, keyframe, model) on synthetic and
# real sequences: ATE and thread-CPU time per frame in one run (a program, not a test).
find_package(TBB REQUIRED)
if(TARGET rgbdflow_eval AND TARGET rgbdflow_io)
  add_executable(bench_depth_tracking tracking_bench.cpp)
  target_include_directories(bench_depth_tracking PRIVATE ${PROJECT_SOURCE_DIR}/bench/common)
  target_link_libraries(bench_depth_tracking PRIVATE rgbdflow_depth_tracking rgbdflow_tsdf rgbdflow_eval
                                                     rgbdflow_io TBB::tbb)
  if(TARGET rgbdflow_synthetic)
    target_link_libraries(bench_depth_tracking PRIVATE rgbdflow_synthetic)
    target_compile_definitions(bench_depth_tracking PRIVATE RGBDFLOW_HAVE_SYNTH=1)
  endif()
  rgbdflow_set_warnings(bench_depth_tracking)
endif()
