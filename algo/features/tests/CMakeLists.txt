rgbdflow_add_gtest(NAME features_test SOURCES features_test.cpp LIBS rgbdflow_features)
