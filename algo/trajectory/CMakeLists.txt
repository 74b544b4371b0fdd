# rgbdflow_trajectory: the absolute camera trajectory of every frame by eq. 11 of the
# enhanced-mapping method (SFM keyframe poses, scaled and registered, ICP in between),
# the keyframe pose graph of the final trajectory (Ceres, only in src/pose_graph.cpp)
# and the output clouds of the trajectory stage.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
find_package(Ceres 2.1 REQUIRED)
rgbdflow_add_algo(NAME trajectory
  SOURCES src/absolute_trajectory.cpp src/trajectory_builder.cpp src/pose_graph.cpp
  DEPS rgbdflow::types Eigen3::Eigen opencv_core
  PRIVATE_DEPS Ceres::ceres)
