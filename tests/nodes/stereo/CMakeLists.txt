# dense_stereo: algorithm tests (synthetic renderer, exact truth) and node tests (harness).
if(TARGET rgbdflow_stereo_algo AND TARGET rgbdflow_synthetic)
  rgbdflow_add_gtest(NAME stereo_algo_test SOURCES stereo_algo_test.cpp
    LIBS rgbdflow_stereo_algo rgbdflow_synthetic)
endif()
if(TARGET rgbdflow_node_dense_stereo AND TARGET rgbdflow_node_vdb_fusion AND TARGET rgbdflow_synthetic)
  rgbdflow_add_gtest(NAME stereo_node_test SOURCES stereo_node_test.cpp
    LIBS rgbdflow::payloads rgbdflow_synthetic rgbdflow_vdb_algo)
  add_dependencies(stereo_node_test rgbdflow_node_dense_stereo rgbdflow_node_vdb_fusion)
endif()
