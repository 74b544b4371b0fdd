# box_measure: box dimensioning on a static platform (depth segmentation + colour edge
# refinement). The algorithm is a static library (rgbdflow_box_algo) that the tests
# and the accuracy benchmark link directly.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
add_library(rgbdflow_box_algo STATIC algo/box_measure.cpp)
set_target_properties(rgbdflow_box_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rgbdflow_box_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/algo)
target_include_directories(rgbdflow_box_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_box_algo PUBLIC Eigen3::Eigen opencv_core opencv_imgproc)
rgbdflow_set_warnings(rgbdflow_box_algo)
rgbdflow_add_node(NAME box_measure SOURCES box_measure_node.cpp LIBS rgbdflow::payloads rgbdflow_box_algo)
