# vdb_bench: rgbdflow vdb_fusion vs Open3D ScalableTSDFVolume (CPU). Open3D is
# linked ONLY here (its config pulls in Eigen3 and fmt, nothing else).
find_package(Open3D QUIET)
if(NOT Open3D_FOUND)
  message(STATUS "vdb_bench: Open3D not found (libopen3d-dev), benchmark not built")
  return()
endif()
find_package(TBB REQUIRED)
add_executable(vdb_bench vdb_bench.cpp)
target_link_libraries(vdb_bench PRIVATE rgbdflow_vdb_algo rgbdflow_synthetic rgbdflow_io Open3D::Open3D TBB::tbb)
rgbdflow_set_warnings(vdb_bench)
