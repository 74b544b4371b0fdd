# rgbdflow_eval: trajectory evaluation (ATE / RPE as the TUM RGB-D benchmark's
# evaluate_ate.py / evaluate_rpe.py define them), the JSON / text report and the
# top-view plot. Used by `rgbdflow eval`, the ate node, tests and benchmarks.
# rgbdflow_io (TUM trajectories, atomic files) is algo/io, added after this folder: the name
# resolves at generation time.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
rgbdflow_add_algo(NAME eval SOURCES src/trajectory_eval.cpp src/plot.cpp src/eval_report.cpp
  DEPS rgbdflow_io Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
target_include_directories(rgbdflow_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
