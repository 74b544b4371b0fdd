# The synthetic point sets are rgbdflow_rigid_testing's (algo/rigid/tests).
rgbdflow_add_gtest(NAME scale_test SOURCES pauta_test.cpp scale_window_test.cpp
  LIBS rgbdflow_scale rgbdflow_rigid_testing)
