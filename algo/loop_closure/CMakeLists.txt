# rgbdflow_loop_closure: loop closures between keyframes for the keyframe pose graph:
# SIFT appearance candidates, ratio-test matches with depth, seeded 3-point RANSAC in
# metric 3D (Horn, eq. 6 via rgbdflow_rigid) and projective ICP refinement on the two
# depth images (rgbdflow_depth_tracking), with every refusal counted by reason.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
find_package(nlohmann_json 3.11 REQUIRED)
rgbdflow_add_algo(NAME loop_closure SOURCES src/loop_detector.cpp
  DEPS rgbdflow::types rgbdflow_depth_tracking Eigen3::Eigen opencv_core
  PRIVATE_DEPS rgbdflow_features rgbdflow_sfm rgbdflow_rigid opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(rgbdflow_loop_closure SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
