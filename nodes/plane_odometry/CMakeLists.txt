# plane_odometry: camera motion from matched planes (algorithm in rgbdflow_planes_algo)
# with a fallback on SIFT keypoints lifted onto the planes (rgbdflow_plane_points_algo,
# which uses the matcher's descriptor matching). rgbdflow_planes_algo comes from
# nodes/planes and rgbdflow_features from algo/features (keep planes in
# RGBDFLOW_NODES); targets are resolved at generate time, so folder order does not matter.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
add_library(rgbdflow_plane_points_algo STATIC algo/plane_points.cpp)
# Users include "plane_odometry/algo/plane_points.hpp".
target_include_directories(rgbdflow_plane_points_algo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_link_libraries(rgbdflow_plane_points_algo PUBLIC rgbdflow_planes_algo rgbdflow_features)
target_compile_features(rgbdflow_plane_points_algo PUBLIC cxx_std_20)
set_target_properties(rgbdflow_plane_points_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
rgbdflow_set_warnings(rgbdflow_plane_points_algo)

rgbdflow_add_node(NAME plane_odometry SOURCES plane_odometry_node.cpp
  LIBS rgbdflow::payloads rgbdflow_planes_algo rgbdflow_plane_points_algo)
