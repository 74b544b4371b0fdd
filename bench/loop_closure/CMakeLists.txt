# Loop closure verification against the ground truth on real frames (a program, not a test).
if(TARGET rgbdflow_loop_closure AND TARGET rgbdflow_io)
  add_executable(bench_loop_closure loop_closure_bench.cpp)
  target_link_libraries(bench_loop_closure PRIVATE rgbdflow_loop_closure rgbdflow_features rgbdflow_io)
  rgbdflow_set_warnings(bench_loop_closure)
endif()
