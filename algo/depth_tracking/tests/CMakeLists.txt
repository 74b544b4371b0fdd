# Algorithm tests of depth_tracking on rendered depth with known motion (box_scene.hpp)
# and, when present, on kitchen-50 (determinism across thread counts).
find_package(TBB REQUIRED)
rgbdflow_add_gtest(NAME depth_tracking_icp_test SOURCES projective_icp_test.cpp LIBS rgbdflow_depth_tracking)
rgbdflow_add_gtest(NAME depth_tracking_tracker_test SOURCES depth_tracker_test.cpp LIBS rgbdflow_depth_tracking)
rgbdflow_add_gtest(NAME depth_tracking_determinism_test SOURCES tracker_determinism_test.cpp
  LIBS rgbdflow_depth_tracking rgbdflow_io TBB::tbb)
