# feature_motion: metric frame-to-keyframe motion from matched keypoints with depth.
find_package(nlohmann_json 3.11 REQUIRED)
rgbdflow_add_node(NAME feature_motion SOURCES feature_motion_node.cpp
  LIBS rgbdflow::payloads rgbdflow_sfm nlohmann_json::nlohmann_json)
rgbdflow_add_node_test(SOURCES feature_motion_test.cpp LIBS rgbdflow_sfm_testing)
