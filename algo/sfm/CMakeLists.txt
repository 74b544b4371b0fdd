# rgbdflow_sfm: two-view structure from motion of the colour-motion stage (section 3.3
# of the enhanced-mapping method): five-point relative pose with LM refinement (Ceres,
# only in src/five_point_refine.cpp), depth-aided outlier rejection, triangulation,
# the colour-depth lookup (eq. 1), the SFM chain of keyframe pairs, and the metric
# motion of a frame against its keyframe from keypoints with depth (feature_motion).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core calib3d)
find_package(Ceres 2.1 REQUIRED)
rgbdflow_add_algo(NAME sfm
  SOURCES src/five_point.cpp src/five_point_refine.cpp src/triangulation.cpp src/depth_lookup.cpp
          src/keyframe_motion.cpp src/sfm_chain.cpp src/feature_motion.cpp
  DEPS rgbdflow::types Eigen3::Eigen opencv_core opencv_calib3d
  PRIVATE_DEPS Ceres::ceres rgbdflow_rigid)
target_include_directories(rgbdflow_sfm SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
