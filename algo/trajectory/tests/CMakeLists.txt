rgbdflow_add_gtest(NAME trajectory_test
  SOURCES absolute_trajectory_test.cpp trajectory_builder_test.cpp pose_graph_test.cpp
  LIBS rgbdflow_trajectory)
