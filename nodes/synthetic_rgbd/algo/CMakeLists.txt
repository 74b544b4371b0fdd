# rgbdflow_synthetic_algo: the synthetic RGB-D scenes, renderer and sensor model as a
# static library, linked by the synthetic_rgbd node and by the tests and benchmarks
# of other areas that need exact ground-truth geometry (distance_to_surface, ...).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
add_library(rgbdflow_synthetic_algo STATIC
  synthetic_scene.cpp
  synthetic_texture.cpp
  synthetic_render.cpp
)
set_target_properties(rgbdflow_synthetic_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rgbdflow_synthetic_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(rgbdflow_synthetic_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_synthetic_algo PUBLIC Eigen3::Eigen opencv_core opencv_imgproc)
if(COMMAND rgbdflow_set_warnings)
  rgbdflow_set_warnings(rgbdflow_synthetic_algo)
endif()
