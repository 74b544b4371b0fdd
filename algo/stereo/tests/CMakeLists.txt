# Algorithm tests of the plane sweep (synthetic renderer, exact truth) and the keyframe policy.
rgbdflow_add_gtest(NAME stereo_plane_sweep_test SOURCES plane_sweep_test.cpp LIBS rgbdflow_stereo rgbdflow_synthetic)
