# The colour-motion stage as a whole: sift -> matcher -> five_point -> triangulation
# through the real plugins (harness chain), and examples/colour_motion.yaml in the
# executor (with the synthetic source and the PLY sink).
if(TARGET rgbdflow_node_sift AND TARGET rgbdflow_node_matcher AND TARGET rgbdflow_node_five_point
   AND TARGET rgbdflow_node_triangulation)
  rgbdflow_add_gtest(NAME colour_nodes_test SOURCES colour_nodes_test.cpp
    LIBS rgbdflow::payloads rgbdflow_sfm_testing opencv_imgproc)
  add_dependencies(colour_nodes_test rgbdflow_node_sift rgbdflow_node_matcher rgbdflow_node_five_point
    rgbdflow_node_triangulation)
  if(TARGET rgbdflow_node_synthetic_rgbd AND TARGET rgbdflow_node_ply_writer)
    rgbdflow_add_gtest(NAME colour_graph_test SOURCES colour_graph_test.cpp
      LIBS rgbdflow::payloads rgbdflow_sfm_testing)
    target_compile_definitions(colour_graph_test PRIVATE RGBDFLOW_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
    add_dependencies(colour_graph_test rgbdflow_node_sift rgbdflow_node_matcher rgbdflow_node_five_point
      rgbdflow_node_triangulation rgbdflow_node_synthetic_rgbd rgbdflow_node_ply_writer)
  endif()
endif()
