# Algorithm tests of the plane sweep (synthetic renderer, exact truth) and the keyframe policy.
rgbdflow_add_gtest(NAME stereo_plane_sweep_test SOURCES plane_sweep_test.cpp LIBS rgbdflow_stereo rgbdflow_synthetic)
rgbdflow_add_gtest(NAME stereo_pair_refine_test SOURCES pair_refine_test.cpp LIBS rgbdflow_stereo rgbdflow_synthetic)
