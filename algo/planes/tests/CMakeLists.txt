# Algorithm tests of rgbdflow_planes on synthetic frames with exact truth.
rgbdflow_add_gtest(NAME planes_test SOURCES planes_test.cpp LIBS rgbdflow_planes rgbdflow_synthetic)
rgbdflow_add_gtest(NAME plane_boundary_test SOURCES plane_boundary_test.cpp
  LIBS rgbdflow_planes rgbdflow_synthetic)
rgbdflow_add_gtest(NAME plane_points_test SOURCES plane_points_test.cpp LIBS rgbdflow_planes rgbdflow_synthetic)
rgbdflow_add_gtest(NAME plane_odometry_test SOURCES plane_odometry_test.cpp
  LIBS rgbdflow_planes rgbdflow_synthetic)
