# rgbdflow_synthetic against exact truth: scenes, renderer, sensor model, frame source.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc features2d)
rgbdflow_add_gtest(NAME synthetic_algo_test SOURCES synthetic_test.cpp
  LIBS rgbdflow_synthetic opencv_features2d opencv_imgproc)
rgbdflow_add_gtest(NAME synthetic_source_test SOURCES source_test.cpp LIBS rgbdflow_synthetic)
