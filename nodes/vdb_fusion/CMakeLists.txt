# vdb_fusion: sparse TSDF fusion on OpenVDB. The algorithm is a static library
# (rgbdflow_vdb_algo, no graph/ dependency; OpenVDB only inside its .cpp files) that
# the node plugin, the tests and the benchmark link.
find_package(TBB REQUIRED)
# Debian ships OpenVDB's find module, not a config package; its FindTBB must come
# after our own find_package(TBB): its module looks for TBB again and must find ours.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB 10 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)

add_library(rgbdflow_vdb_algo STATIC
  algo/tsdf_volume.cpp
  algo/tsdf_extract.cpp
  algo/tsdf_raycast.cpp)
# Users include "vdb_fusion/algo/tsdf_volume.hpp".
target_include_directories(rgbdflow_vdb_algo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(rgbdflow_vdb_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_vdb_algo PUBLIC Eigen3::Eigen opencv_core PRIVATE OpenVDB::openvdb TBB::tbb rgbdflow_io)
target_compile_features(rgbdflow_vdb_algo PUBLIC cxx_std_20)
# Default visibility: OpenVDB's header-instantiated statics (grid/tree type
# registries) compiled with -fvisibility=hidden crash inside openvdb::initialize().
set_target_properties(rgbdflow_vdb_algo PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
rgbdflow_set_warnings(rgbdflow_vdb_algo)

rgbdflow_add_node(NAME vdb_fusion
  SOURCES vdb_fusion_node.cpp
  LIBS rgbdflow::payloads rgbdflow_vdb_algo rgbdflow_io opencv_imgcodecs)
