# rgbdflow_synthetic: the synthetic RGB-D scenes, renderer and sensor model, and the
# frame source of the synthetic_rgbd node; linked by the tests and benchmarks of
# other areas that need exact ground-truth geometry (distance_to_surface, ...).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_algo(NAME synthetic
  SOURCES src/scene.cpp src/texture.cpp src/render.cpp src/source.cpp
  DEPS rgbdflow::types Eigen3::Eigen opencv_core opencv_imgproc)
target_include_directories(rgbdflow_synthetic SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
