# dense_stereo: plane-sweep stereo between keyframes with known poses (dense depth of
# the far field from colour). The algorithm is a static library (no graph/ include)
# linked by the node, its tests and the benchmark.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
add_library(rgbdflow_stereo_algo STATIC algo/plane_sweep.cpp)
# Users include "dense_stereo/algo/<file>.hpp".
target_include_directories(rgbdflow_stereo_algo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(rgbdflow_stereo_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_stereo_algo PUBLIC Eigen3::Eigen opencv_core PRIVATE opencv_imgproc)
target_compile_features(rgbdflow_stereo_algo PUBLIC cxx_std_20)
set_target_properties(rgbdflow_stereo_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
rgbdflow_set_warnings(rgbdflow_stereo_algo)

rgbdflow_add_node(NAME dense_stereo SOURCES dense_stereo_node.cpp
  LIBS rgbdflow::payloads rgbdflow_stereo_algo)
