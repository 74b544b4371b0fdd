# bench_stereo: the far field of the main job's map (sensor depth, sparse SFM points,
# dense stereo) against exact synthetic truth and a kitchen reference map.
if(TARGET rgbdflow_stereo AND TARGET rgbdflow_synthetic AND TARGET rgbdflow_tsdf)
  add_executable(bench_stereo stereo_bench.cpp)
  target_link_libraries(bench_stereo PRIVATE rgbdflow_graph rgbdflow::payloads rgbdflow_stereo
    rgbdflow_synthetic rgbdflow_tsdf opencv_imgcodecs)
  target_compile_definitions(bench_stereo PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
  target_include_directories(bench_stereo PRIVATE ${PROJECT_SOURCE_DIR}/bench/common)
  rgbdflow_set_warnings(bench_stereo)
endif()
