# trajectory: absolute camera trajectory for every frame (eq. 11) + output point clouds.
add_library(rgbdflow_trajectory_algo STATIC algo/absolute_trajectory.cpp)
target_include_directories(rgbdflow_trajectory_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rgbdflow_trajectory_algo PUBLIC Eigen3::Eigen)
rgbdflow_set_warnings(rgbdflow_trajectory_algo)

rgbdflow_add_node(NAME trajectory SOURCES trajectory_node.cpp LIBS rgbdflow::payloads rgbdflow_trajectory_algo)
