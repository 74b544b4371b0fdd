# rgbdflow_io on plain types and real files: PLY, TUM trajectories, intrinsics YAML,
# PNG files, atomic writes, playback / pacing, the TUM RGB-D reader.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)
# Test helpers (temporary directory, a tiny TUM RGB-D folder, kitchen-50's location)
# shared by the tests of rgbdflow_io, of the nodes using it and of the data tools.
add_library(rgbdflow_io_test_util INTERFACE)
target_include_directories(rgbdflow_io_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rgbdflow_io_test_util INTERFACE opencv_core opencv_imgcodecs)

rgbdflow_add_gtest(NAME io_formats_test SOURCES formats_test.cpp LIBS rgbdflow_io rgbdflow_io_test_util)
rgbdflow_add_gtest(NAME io_atomic_file_test SOURCES atomic_file_test.cpp LIBS rgbdflow_io rgbdflow_io_test_util)
rgbdflow_add_gtest(NAME io_playback_test SOURCES playback_test.cpp LIBS rgbdflow_io)
rgbdflow_add_gtest(NAME io_tum_reader_test SOURCES tum_reader_test.cpp LIBS rgbdflow_io rgbdflow_io_test_util)
