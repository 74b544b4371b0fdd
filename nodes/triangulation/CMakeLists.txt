# triangulation: space intersection of the inlier tie points in the SFM frame, each
# paired with its depth point (eq. 1). Also hosts the colour-depth lookup shared with
# five_point (rgbdflow_colour_geometry).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
add_library(rgbdflow_colour_geometry STATIC algo/depth_lookup.cpp algo/triangulation.cpp)
target_include_directories(rgbdflow_colour_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/algo)
target_include_directories(rgbdflow_colour_geometry SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_colour_geometry PUBLIC Eigen3::Eigen opencv_core)
rgbdflow_set_warnings(rgbdflow_colour_geometry)

rgbdflow_add_node(NAME triangulation SOURCES triangulation_node.cpp
  LIBS rgbdflow::payloads rgbdflow_colour_geometry)
