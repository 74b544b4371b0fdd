# Peak memory of a graph whose node holds frames back, at two run lengths.
add_executable(bench_held_memory held_memory_bench.cpp)
target_link_libraries(bench_held_memory PRIVATE rgbdflow_graph)
rgbdflow_set_warnings(bench_held_memory)
