# Sparse TSDF fusion on OpenVDB (integrate, extract, ray-cast, render, .vdb files) and
# the fusion session of a stream (pose source, far-field policy, snapshots, updates,
# output files). OpenVDB stays inside the .cpp files: no OpenVDB type in a header.
find_package(TBB REQUIRED)
# Debian ships OpenVDB's find module, not a config package; its FindTBB must come
# after our own find_package(TBB): its module looks for TBB again and must find ours.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB 10 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)
find_package(zstd 1.5 REQUIRED)    # the kept frames' lossless depth (default)
find_package(charls 2.4 REQUIRED)  # JPEG-LS, the kept frames' lossless depth (option)
rgbdflow_add_algo(NAME tsdf
  SOURCES src/tsdf_volume.cpp src/tsdf_extract.cpp src/tsdf_raycast.cpp src/map_fusion.cpp src/frame_store.cpp
    src/depth_codec.cpp
  DEPS rgbdflow::types Eigen3::Eigen opencv_core
  PRIVATE_DEPS OpenVDB::openvdb TBB::tbb rgbdflow_io opencv_imgcodecs zstd::libzstd_shared charls)
target_compile_features(rgbdflow_tsdf PUBLIC cxx_std_20)
# Default visibility: OpenVDB's header-instantiated statics (grid/tree type
# registries) compiled with -fvisibility=hidden crash inside openvdb::initialize().
set_target_properties(rgbdflow_tsdf PROPERTIES CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
