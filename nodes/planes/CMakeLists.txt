# planes: AHC plane extraction on the organised depth cloud. The algorithms of the
# winner-take-all area (plane fit, extraction, plane motion, WTA plane map) are a
# static library, rgbdflow_planes_algo, linked by planes, plane_odometry,
# wta_scorer, plane_boundary, the tests and the benchmarks.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
add_library(rgbdflow_planes_algo STATIC
  algo/plane_fit.cpp
  algo/plane_extraction.cpp
  algo/plane_motion.cpp
  algo/wta_plane_map.cpp)
# Users include "planes/algo/<file>.hpp".
target_include_directories(rgbdflow_planes_algo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(rgbdflow_planes_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_planes_algo PUBLIC Eigen3::Eigen opencv_core)
target_compile_features(rgbdflow_planes_algo PUBLIC cxx_std_20)
set_target_properties(rgbdflow_planes_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
rgbdflow_set_warnings(rgbdflow_planes_algo)

rgbdflow_add_node(NAME planes SOURCES planes_node.cpp LIBS rgbdflow::payloads rgbdflow_planes_algo)
