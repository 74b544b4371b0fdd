# Colour-motion tests: algorithm tier (synthetic truth) and node tier (harness).
rgbdflow_add_gtest(NAME colour_algo_test SOURCES colour_algo_test.cpp
  LIBS rgbdflow_sift_algo rgbdflow_matcher_algo rgbdflow_five_point_algo rgbdflow_colour_geometry)
target_include_directories(colour_algo_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

rgbdflow_add_gtest(NAME colour_node_test SOURCES colour_node_test.cpp LIBS rgbdflow::payloads opencv_imgproc)
target_include_directories(colour_node_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(colour_node_test rgbdflow_node_sift rgbdflow_node_matcher rgbdflow_node_five_point
  rgbdflow_node_triangulation)

# Graph tier: the example YAML in the executor (needs the synthetic source and the PLY sink).
if(TARGET rgbdflow_node_synthetic_rgbd AND TARGET rgbdflow_node_ply_writer)
  rgbdflow_add_gtest(NAME colour_graph_test SOURCES colour_graph_test.cpp LIBS rgbdflow::payloads)
  target_include_directories(colour_graph_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(colour_graph_test PRIVATE RGBDFLOW_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
  add_dependencies(colour_graph_test rgbdflow_node_sift rgbdflow_node_matcher rgbdflow_node_five_point
    rgbdflow_node_triangulation rgbdflow_node_synthetic_rgbd rgbdflow_node_ply_writer)
endif()
