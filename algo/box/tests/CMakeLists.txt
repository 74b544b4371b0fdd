# Algorithm tests of rgbdflow_box on short synthetic production-line sequences.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_gtest(NAME box_measure_test SOURCES box_measure_test.cpp
  LIBS rgbdflow_box rgbdflow_synthetic opencv_imgproc)
