# rgbdflow_io: file formats shared by the data nodes, `rgbdflow eval`, `rgbdflow
# calibrate`, tests and benchmarks: binary PLY, TUM trajectories, the intrinsics
# YAML and the TUM RGB-D directory reader. Plain functions, no include of graph/src.
# Not a node: a static library (PIC) linked into the nodes and tools that need it.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)
add_library(rgbdflow_io STATIC
  src/io_result.cpp
  src/atomic_file.cpp
  src/pacer.cpp
  src/ply.cpp
  src/trajectory.cpp
  src/camera_yaml.cpp
  src/tum_dataset.cpp
)
add_library(rgbdflow::io ALIAS rgbdflow_io)
set_target_properties(rgbdflow_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rgbdflow_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_io PUBLIC rgbdflow::types Eigen3::Eigen opencv_core
  PRIVATE opencv_imgcodecs yaml-cpp)
target_include_directories(rgbdflow_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
rgbdflow_set_warnings(rgbdflow_io)
