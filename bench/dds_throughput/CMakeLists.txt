# dds_bench: 640x480 RGB-D frames to a subscriber in a second process, rgbdflow's
# publish path (tap -> queue -> writer thread -> convert -> DataWriter; reader ->
# RgbdFrame) against a minimal raw Fast DDS publisher/subscriber of the same payload,
# plus the CPU cost of telemetry.
if(NOT RGBDFLOW_BUILD_DDS OR NOT TARGET rgbdflow_dds)
  return()
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
add_executable(dds_bench dds_bench.cpp)
target_link_libraries(dds_bench PRIVATE rgbdflow_dds_internal rgbdflow_graph opencv_core)
rgbdflow_set_warnings(dds_bench)
