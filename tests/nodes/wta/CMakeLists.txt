# Winner-take-all area: sharpness / flatness scorer, AHC planes, plane odometry,
# plane boundaries, WTA plane map. Algorithm tests on synthetic data with exact truth
# and node tests through the harness.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_gtest(NAME wta_planes_test SOURCES planes_algo_test.cpp
  LIBS rgbdflow_planes_algo rgbdflow_synthetic)
rgbdflow_add_gtest(NAME wta_scorer_test SOURCES scorer_algo_test.cpp
  LIBS rgbdflow_wta_algo rgbdflow_planes_algo rgbdflow_synthetic opencv_imgproc)
rgbdflow_add_gtest(NAME wta_nodes_test SOURCES wta_nodes_test.cpp
  LIBS rgbdflow::payloads rgbdflow_synthetic opencv_imgproc)
add_dependencies(wta_nodes_test rgbdflow_node_planes rgbdflow_node_wta_scorer rgbdflow_node_plane_odometry
  rgbdflow_node_plane_boundary)
# The point fallback of plane_odometry is fed by the sift node; the flatness gate is
# checked on the synthetic_rgbd node's noisy frames.
foreach(node sift synthetic_rgbd)
  if(TARGET rgbdflow_node_${node})
    add_dependencies(wta_nodes_test rgbdflow_node_${node})
  endif()
endforeach()
rgbdflow_add_gtest(NAME wta_boundary_test SOURCES boundary_algo_test.cpp
  LIBS rgbdflow_boundary_algo rgbdflow_planes_algo rgbdflow_synthetic)
if(TARGET rgbdflow_plane_points_algo)
  rgbdflow_add_gtest(NAME wta_plane_points_test SOURCES plane_points_test.cpp
    LIBS rgbdflow_plane_points_algo rgbdflow_synthetic)
endif()
