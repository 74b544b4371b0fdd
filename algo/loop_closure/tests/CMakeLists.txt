# Keyframes of the synthetic room at chosen poses (a revisit, a view elsewhere), for this
# library's tests and the loop_closure node test.
add_library(rgbdflow_loop_closure_testing INTERFACE)
target_include_directories(rgbdflow_loop_closure_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_loop_closure_testing INTERFACE rgbdflow_features rgbdflow_synthetic rgbdflow::types)

rgbdflow_add_gtest(NAME loop_closure_test SOURCES loop_detector_test.cpp
  LIBS rgbdflow_loop_closure rgbdflow_loop_closure_testing)
