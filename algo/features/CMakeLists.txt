# rgbdflow_features: SIFT keypoints and descriptors (OpenCV features2d), FLANN /
# brute-force descriptor matching with ratio test and mutual check, and the keyframe
# matcher of the colour-motion stage (section 3.3 of the enhanced-mapping method).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc features2d flann video)
rgbdflow_add_algo(NAME features
  SOURCES src/sift.cpp src/dog.cpp src/matching.cpp src/keyframe_matcher.cpp src/keyframe_gate.cpp
  DEPS rgbdflow::types opencv_core opencv_imgproc opencv_features2d opencv_flann opencv_video)
target_include_directories(rgbdflow_features SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
