# Algorithm tests of the sparse TSDF: analytic scenes with exact truth
# (analytic_scene.hpp), and the .vdb file read with OpenVDB itself.
rgbdflow_add_gtest(NAME tsdf_volume_test SOURCES tsdf_volume_test.cpp LIBS rgbdflow_tsdf)
rgbdflow_add_gtest(NAME tsdf_vdb_file_test SOURCES vdb_file_test.cpp LIBS rgbdflow_tsdf OpenVDB::openvdb TBB::tbb)
if(TARGET tsdf_vdb_file_test)
  # OpenVDB's header-instantiated type registries need default visibility (as rgbdflow_tsdf).
  set_target_properties(tsdf_vdb_file_test PROPERTIES CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
endif()
rgbdflow_add_gtest(NAME tsdf_map_fusion_test SOURCES map_fusion_test.cpp LIBS rgbdflow_tsdf)
rgbdflow_add_gtest(NAME tsdf_depth_codec_test SOURCES depth_codec_test.cpp LIBS rgbdflow_tsdf opencv_imgcodecs)
