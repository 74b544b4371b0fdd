# rgbdflow_calib on a rendered checkerboard rig with known intrinsics and extrinsics.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
rgbdflow_add_gtest(NAME calibrate_test SOURCES calibrate_test.cpp
  LIBS rgbdflow_calib rgbdflow_io rgbdflow_io_test_util opencv_imgproc opencv_imgcodecs)
