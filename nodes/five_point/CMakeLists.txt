# five_point: essential matrix (five-point, USAC), pose recovery, depth-aided
# outlier rejection, LM refinement (Ceres, only in algo/five_point_refine.cpp).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core calib3d)
find_package(Ceres 2.1 REQUIRED)
add_library(rgbdflow_five_point_algo STATIC algo/five_point.cpp algo/five_point_refine.cpp)
target_include_directories(rgbdflow_five_point_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/algo)
target_include_directories(rgbdflow_five_point_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_five_point_algo PUBLIC Eigen3::Eigen opencv_core opencv_calib3d PRIVATE Ceres::ceres)
rgbdflow_set_warnings(rgbdflow_five_point_algo)

# The depth lookup (colour pixel -> depth point) lives in the triangulation node's algo.
rgbdflow_add_node(NAME five_point SOURCES five_point_node.cpp
  LIBS rgbdflow::payloads rgbdflow_five_point_algo rgbdflow_colour_geometry
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/../triangulation)
