# rgbdflow_io: file formats and dataset reading shared by the source and sink nodes,
# `rgbdflow eval`, `rgbdflow calibrate`, tests and benchmarks: binary PLY, TUM
# trajectories, the intrinsics YAML, the TUM RGB-D directory reader, atomic file
# writes and live-mode pacing. Plain functions on rgbdflow::types, no runtime.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)
rgbdflow_add_algo(NAME io
  SOURCES src/io_result.cpp src/atomic_file.cpp src/pacer.cpp src/ply.cpp src/trajectory.cpp
          src/camera_yaml.cpp src/tum_dataset.cpp src/playback.cpp src/env.cpp
          src/image_file.cpp
  DEPS rgbdflow::types Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgcodecs yaml-cpp)
add_library(rgbdflow::io ALIAS rgbdflow_io)
target_include_directories(rgbdflow_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
