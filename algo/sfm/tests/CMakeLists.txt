# Synthetic scenes with known truth for the colour-motion tests (this library's, the
# sift / matcher / five_point / triangulation node tests and the colour_motion
# integration tests, the feature_motion node test): two-view correspondences and a
# ray-cast RGB-D plane scene.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
add_library(rgbdflow_sfm_testing INTERFACE)
target_include_directories(rgbdflow_sfm_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_sfm_testing INTERFACE rgbdflow_sfm rgbdflow_features rgbdflow::types opencv_imgproc)

rgbdflow_add_gtest(NAME sfm_test SOURCES sfm_test.cpp keyframe_motion_test.cpp sfm_chain_test.cpp feature_motion_test.cpp
  LIBS rgbdflow_sfm rgbdflow_sfm_testing)
