# Winner-take-all benchmarks: AHC planes vs PCL OrganizedMultiPlaneSegmentation
# (speed and plane-fit RMS), and the WTA accuracy benchmark (Chamfer / ATE).
find_package(PCL 1.13 QUIET COMPONENTS common features segmentation)
if(PCL_FOUND)
  add_executable(wta_planes_bench planes_bench.cpp)
  target_include_directories(wta_planes_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(wta_planes_bench PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(wta_planes_bench PRIVATE rgbdflow_planes_algo rgbdflow_synthetic_algo ${PCL_LIBRARIES})
  rgbdflow_set_warnings(wta_planes_bench)
else()
  message(STATUS "wta: PCL not found, wta_planes_bench not built")
endif()

if(TARGET rgbdflow_vdb_algo AND TARGET rgbdflow_plane_points_algo AND TARGET rgbdflow_sift_algo)
  add_executable(wta_accuracy_bench wta_accuracy_bench.cpp)
  target_link_libraries(wta_accuracy_bench PRIVATE rgbdflow_planes_algo rgbdflow_wta_algo rgbdflow_synthetic_algo
    rgbdflow_vdb_algo rgbdflow_plane_points_algo rgbdflow_sift_algo)
  rgbdflow_set_warnings(wta_accuracy_bench)
else()
  message(STATUS "wta: vdb_fusion, plane_odometry or sift not in the build, wta_accuracy_bench not built")
endif()
