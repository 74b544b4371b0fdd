# ICP speed and accuracy against PCL (a program, not a test); needs depth_tracking
# built with PCL.
get_target_property(depth_tracking_defs rgbdflow_depth_tracking INTERFACE_COMPILE_DEFINITIONS)
if("RGBDFLOW_HAVE_PCL=1" IN_LIST depth_tracking_defs AND TARGET rgbdflow_eval)
  add_executable(bench_mapping_icp icp_bench.cpp)
  target_include_directories(bench_mapping_icp PRIVATE ${PROJECT_SOURCE_DIR}/algo/depth_tracking/tests
                                                     ${PROJECT_SOURCE_DIR}/bench/common)
  target_link_libraries(bench_mapping_icp PRIVATE rgbdflow_depth_tracking rgbdflow_eval rgbdflow_io)
  if(TARGET rgbdflow_synthetic)
    target_link_libraries(bench_mapping_icp PRIVATE rgbdflow_synthetic)
    target_compile_definitions(bench_mapping_icp PRIVATE RGBDFLOW_HAVE_SYNTH=1)
  endif()
  rgbdflow_set_warnings(bench_mapping_icp)
endif()
