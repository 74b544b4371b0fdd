# matcher: FLANN descriptor matching against the keyframe, ratio test, mutual check,
# keyframe selection.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core features2d flann)
add_library(rgbdflow_matcher_algo STATIC algo/descriptor_matching.cpp)
target_include_directories(rgbdflow_matcher_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/algo)
target_include_directories(rgbdflow_matcher_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_matcher_algo PUBLIC opencv_core opencv_features2d opencv_flann)
rgbdflow_set_warnings(rgbdflow_matcher_algo)

rgbdflow_add_node(NAME matcher SOURCES matcher_node.cpp LIBS rgbdflow::payloads rgbdflow_matcher_algo)
