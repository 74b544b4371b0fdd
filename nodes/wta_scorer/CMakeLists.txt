# wta_scorer: winner-take-all frame quality (spectral sharpness, plane flatness,
# fitness against the global WTA plane map), gating and the plane map itself.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
add_library(rgbdflow_wta_algo STATIC algo/sharpness.cpp algo/frame_quality.cpp)
# Users include "wta_scorer/algo/<file>.hpp".
target_include_directories(rgbdflow_wta_algo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(rgbdflow_wta_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_wta_algo PUBLIC opencv_core opencv_imgproc)
target_compile_features(rgbdflow_wta_algo PUBLIC cxx_std_20)
set_target_properties(rgbdflow_wta_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
rgbdflow_set_warnings(rgbdflow_wta_algo)

# rgbdflow_planes_algo comes from nodes/planes (keep 'planes' in RGBDFLOW_NODES); the
# target is resolved at generate time, so folder order does not matter.
rgbdflow_add_node(NAME wta_scorer SOURCES wta_scorer_node.cpp
  LIBS rgbdflow::payloads rgbdflow_wta_algo rgbdflow_planes_algo)
