# Colour-motion benchmark: accuracy (synthetic room/corridor, kitchen-50), speed, node
# overhead, parallel throughput. A program, not a test.
rgbdflow_requires_nodes(sift matcher five_point triangulation)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d)
add_executable(colour_bench colour_bench.cpp)
target_link_libraries(colour_bench PRIVATE rgbdflow_graph rgbdflow_harness rgbdflow::payloads rgbdflow_features rgbdflow_sfm
  rgbdflow_synthetic opencv_imgcodecs)
rgbdflow_set_warnings(colour_bench)
add_dependencies(colour_bench ${required_node_targets})
