# vdb_fusion: sparse OpenVDB TSDF fusion of a stream (algo/tsdf).
rgbdflow_add_node(NAME vdb_fusion SOURCES vdb_fusion_node.cpp LIBS rgbdflow::payloads rgbdflow_tsdf)
rgbdflow_add_node_test(SOURCES vdb_fusion_test.cpp LIBS rgbdflow_tsdf opencv_imgcodecs)
if(TARGET vdb_fusion_node_test)
  target_include_directories(vdb_fusion_node_test PRIVATE ${PROJECT_SOURCE_DIR}/algo/tsdf/tests)
endif()
