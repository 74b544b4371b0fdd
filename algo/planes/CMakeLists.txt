# Planes of depth frames: AHC extraction and plane fit, plane-to-plane motion and
# odometry with keypoints lifted onto the planes, boundary refinement in the colour
# image, the winner-take-all plane map. The keypoint matching is the matcher's.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_algo(NAME planes
  SOURCES src/plane_fit.cpp src/plane_extraction.cpp src/plane_motion.cpp src/plane_odometry.cpp
          src/plane_points.cpp src/plane_boundary.cpp src/wta_plane_map.cpp
  DEPS rgbdflow::types rgbdflow_features opencv_core
  PRIVATE_DEPS opencv_imgproc)
