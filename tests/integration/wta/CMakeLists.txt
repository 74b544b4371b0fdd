# The winner-take-all nodes together (synthetic_rgbd, sift, planes, wta_scorer,
# plane_odometry) through the real plugins.
set(wta_nodes synthetic_rgbd sift planes wta_scorer plane_odometry)
set(wta_missing)
foreach(node ${wta_nodes})
  if(NOT TARGET rgbdflow_node_${node})
    list(APPEND wta_missing ${node})
  endif()
endforeach()
if(wta_missing)
  message(STATUS "integration/wta: not built (nodes not in the build: ${wta_missing})")
  return()
endif()
rgbdflow_add_gtest(NAME integration_wta_test SOURCES wta_pipeline_test.cpp
  LIBS rgbdflow::payloads rgbdflow_synthetic LABELS integration)
foreach(node ${wta_nodes})
  add_dependencies(integration_wta_test rgbdflow_node_${node})
endforeach()
