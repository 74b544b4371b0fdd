# Box dimensioning accuracy benchmark: RMS and worst-case dimension error of
# box_measure over synthetic production-line boxes, depth-only and colour-refined.
add_executable(box_accuracy_bench box_accuracy_bench.cpp)
target_link_libraries(box_accuracy_bench PRIVATE rgbdflow_box_algo rgbdflow_synthetic)
rgbdflow_set_warnings(box_accuracy_bench)
