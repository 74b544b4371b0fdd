# End-to-end benchmark of the main job: throughput, CPU per node, source-to-pose
# latency, peak memory and the accuracy of the same run.
if(TARGET rgbdflow_eval)
  add_executable(bench_main_job main_job_bench.cpp)
  target_link_libraries(bench_main_job PRIVATE rgbdflow_graph rgbdflow::payloads rgbdflow_eval rgbdflow_io yaml-cpp)
  target_compile_definitions(bench_main_job PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
  rgbdflow_set_warnings(bench_main_job)
endif()

# SIFT's doubled first octave against native-resolution detection, on the same inputs.
add_executable(bench_sift_octave sift_octave_bench.cpp)
target_link_libraries(bench_sift_octave PRIVATE rgbdflow_features rgbdflow_synthetic opencv_imgcodecs)
rgbdflow_set_warnings(bench_sift_octave)
