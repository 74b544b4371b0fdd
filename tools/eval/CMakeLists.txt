# rgbdflow_eval: trajectory evaluation (ATE / RPE as the TUM RGB-D benchmark's
# evaluate_ate.py / evaluate_rpe.py define them) and the top-view plot. Plain
# library used by `rgbdflow eval` and the tests.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(rgbdflow_eval STATIC src/trajectory_eval.cpp src/plot.cpp src/eval_report.cpp)
add_library(rgbdflow::eval ALIAS rgbdflow_eval)
set_target_properties(rgbdflow_eval PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rgbdflow_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_eval PUBLIC rgbdflow_io Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
target_include_directories(rgbdflow_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
rgbdflow_set_warnings(rgbdflow_eval)
if(RGBDFLOW_BUILD_TESTS)
  add_subdirectory(tests)
endif()
