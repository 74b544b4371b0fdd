# plane_boundary: plane boundaries traced on the depth labels, refined on colour line
# segments (LSD) and lifted back onto the planes. Algorithm: rgbdflow_boundary_algo.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
add_library(rgbdflow_boundary_algo STATIC algo/plane_boundary.cpp)
target_include_directories(rgbdflow_boundary_algo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(rgbdflow_boundary_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_boundary_algo PUBLIC Eigen3::Eigen opencv_core opencv_imgproc)
target_compile_features(rgbdflow_boundary_algo PUBLIC cxx_std_20)
set_target_properties(rgbdflow_boundary_algo PROPERTIES POSITION_INDEPENDENT_CODE ON)
rgbdflow_set_warnings(rgbdflow_boundary_algo)

rgbdflow_add_node(NAME plane_boundary SOURCES plane_boundary_node.cpp LIBS rgbdflow::payloads rgbdflow_boundary_algo)
