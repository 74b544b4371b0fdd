# The colour-motion stage as a whole: sift -> matcher -> five_point -> triangulation
# through the real plugins (harness chain), and examples/colour_motion.yaml in the
# executor (with the synthetic source and the PLY sink).
rgbdflow_requires_nodes(sift matcher five_point triangulation synthetic_rgbd ply_writer)
rgbdflow_add_gtest(NAME colour_nodes_test SOURCES colour_nodes_test.cpp
  LIBS rgbdflow::payloads rgbdflow_sfm_testing opencv_imgproc)
add_dependencies(colour_nodes_test ${required_node_targets})
rgbdflow_add_gtest(NAME colour_graph_test SOURCES colour_graph_test.cpp
  LIBS rgbdflow::payloads rgbdflow_sfm_testing)
target_compile_definitions(colour_graph_test PRIVATE RGBDFLOW_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
add_dependencies(colour_graph_test ${required_node_targets})
