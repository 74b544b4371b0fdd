# Tests of the data area: rgbdflow_io formats, TUM reader, eval, calibrate,
# and (when the runtime is built) the data nodes through the harness and graphs.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
rgbdflow_add_gtest(NAME data_eval_test SOURCES data_eval_test.cpp LIBS rgbdflow_eval rgbdflow_io)
rgbdflow_add_gtest(NAME data_io_test SOURCES data_io_test.cpp LIBS rgbdflow_io opencv_imgcodecs)
rgbdflow_add_gtest(NAME data_tum_reader_test SOURCES data_tum_reader_test.cpp LIBS rgbdflow_io opencv_imgcodecs)
