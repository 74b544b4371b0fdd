# sift: SIFT keypoints + descriptors of the colour image (stateless).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc features2d)
add_library(rgbdflow_sift_algo STATIC algo/sift_features.cpp)
target_include_directories(rgbdflow_sift_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/algo)
target_include_directories(rgbdflow_sift_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_sift_algo PUBLIC opencv_core opencv_imgproc opencv_features2d)
rgbdflow_set_warnings(rgbdflow_sift_algo)

rgbdflow_add_node(NAME sift SOURCES sift_node.cpp LIBS rgbdflow::payloads rgbdflow_sift_algo)
