# The plain data types of rgbdflow (camera, poses, clouds, RGB-D frames, features,
# planes, maps...): header-only, Eigen and OpenCV core only, no runtime. Algorithms
# and node adapters share them; sdk/payloads registers them as edge payloads.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
add_library(rgbdflow_types INTERFACE)
add_library(rgbdflow::types ALIAS rgbdflow_types)
set_target_properties(rgbdflow_types PROPERTIES EXPORT_NAME types)
target_include_directories(rgbdflow_types INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rgbdflow_types INTERFACE Eigen3::Eigen opencv_core)
target_include_directories(rgbdflow_types SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
install(TARGETS rgbdflow_types EXPORT rgbdflowTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
