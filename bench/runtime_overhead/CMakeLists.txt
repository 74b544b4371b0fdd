# Runtime benchmark: rgbdflow's scheduler against oneTBB flow_graph, same topologies.
find_package(TBB REQUIRED)
add_executable(bench_graph graph_bench.cpp)
target_link_libraries(bench_graph PRIVATE rgbdflow_graph TBB::tbb)
rgbdflow_set_warnings(bench_graph)
