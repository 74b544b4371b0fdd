# Soak benchmark: a paced synthetic source with a slow consumer for N minutes;
# RSS and source lag over time (first vs last minute, slope).
if(TARGET rgbdflow_node_synthetic_rgbd)
  add_executable(bench_soak soak_bench.cpp)
  target_link_libraries(bench_soak PRIVATE rgbdflow_graph rgbdflow::payloads rgbdflow_summary)
  add_dependencies(bench_soak rgbdflow_node_synthetic_rgbd)
  rgbdflow_set_warnings(bench_soak)
endif()
