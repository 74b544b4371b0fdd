# Algorithm tests of rgbdflow_quality: sharpness and flatness on synthetic frames, the
# gate and the scorer's plane map on plain types.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_gtest(NAME quality_test SOURCES quality_test.cpp
  LIBS rgbdflow_quality rgbdflow_planes rgbdflow_synthetic opencv_imgproc)
rgbdflow_add_gtest(NAME wta_scorer_test SOURCES wta_scorer_test.cpp LIBS rgbdflow_quality rgbdflow_synthetic)
