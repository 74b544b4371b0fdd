# Renderer speed: frames/s per scene on one thread (target >= 60 at 640x480).
add_executable(synthetic_bench synthetic_bench.cpp)
target_link_libraries(synthetic_bench PRIVATE rgbdflow_synthetic)
rgbdflow_set_warnings(synthetic_bench)
