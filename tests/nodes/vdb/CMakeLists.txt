# vdb_fusion: algorithm tests (analytic scenes, exact truth) and node tests (harness).
rgbdflow_add_gtest(NAME vdb_algo_test SOURCES vdb_algo_test.cpp LIBS rgbdflow_vdb_algo)
rgbdflow_add_gtest(NAME vdb_node_test SOURCES vdb_node_test.cpp LIBS rgbdflow::payloads rgbdflow_vdb_algo opencv_imgcodecs)
add_dependencies(vdb_node_test rgbdflow_node_vdb_fusion)
# The .vdb file read with OpenVDB itself (grid names, classes, colour range).
find_package(TBB REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB 10 REQUIRED)
rgbdflow_add_gtest(NAME vdb_file_test SOURCES vdb_file_test.cpp LIBS rgbdflow_vdb_algo OpenVDB::openvdb TBB::tbb)
# OpenVDB's header-instantiated type registries need default visibility (as rgbdflow_vdb_algo).
set_target_properties(vdb_file_test PROPERTIES CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
