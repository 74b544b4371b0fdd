# Corresponding point sets with a known similarity and outliers, shared by the scale
# and rigid tests and the pauta / besl node tests.
add_library(rgbdflow_rigid_testing INTERFACE)
target_include_directories(rgbdflow_rigid_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_rigid_testing INTERFACE Eigen3::Eigen)

rgbdflow_add_gtest(NAME rigid_test SOURCES besl_test.cpp registration_test.cpp
  LIBS rgbdflow_rigid rgbdflow_rigid_testing)
