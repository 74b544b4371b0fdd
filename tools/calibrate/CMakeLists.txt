# rgbdflow_calib: checkerboard calibration of a colour and an infrared camera
# (OpenCV calib3d), optionally their stereo extrinsics; used by `rgbdflow calibrate`.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_library(rgbdflow_calib STATIC src/calibrate.cpp)
add_library(rgbdflow::calib ALIAS rgbdflow_calib)
set_target_properties(rgbdflow_calib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rgbdflow_calib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_calib PUBLIC rgbdflow_io opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(rgbdflow_calib SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
rgbdflow_set_warnings(rgbdflow_calib)
if(RGBDFLOW_BUILD_TESTS)
  add_subdirectory(tests)
endif()
