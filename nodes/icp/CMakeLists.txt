# icp: depth frame alignment (projective point-to-plane, Eigen) + PCL GICP option.
# PCL is confined to one translation unit (algo/pcl_registration.cpp) in its own static
# library: its headers cost ~16 s / 1 GB per TU and drag VTK include paths.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
add_library(rgbdflow_icp_algo STATIC algo/projective_icp.cpp)
target_include_directories(rgbdflow_icp_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(rgbdflow_icp_algo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rgbdflow_icp_algo PUBLIC Eigen3::Eigen opencv_core)
rgbdflow_set_warnings(rgbdflow_icp_algo)

find_package(PCL 1.13 QUIET COMPONENTS common kdtree search registration filters)
if(PCL_FOUND)
  add_library(rgbdflow_icp_pcl STATIC algo/pcl_registration.cpp)
  target_include_directories(rgbdflow_icp_pcl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_include_directories(rgbdflow_icp_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(rgbdflow_icp_pcl PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(rgbdflow_icp_pcl PUBLIC Eigen3::Eigen PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(rgbdflow_icp_pcl INTERFACE RGBDFLOW_HAVE_PCL=1)
  rgbdflow_set_warnings(rgbdflow_icp_pcl)
  set(icp_pcl rgbdflow_icp_pcl)
else()
  message(STATUS "icp: PCL not found, method 'gicp' disabled")
  set(icp_pcl "")
endif()

# The tracker (frame / keyframe / model reference) owns a sparse TSDF through the vdb
# algorithm library (OpenVDB stays inside that library's .cpp files).
add_library(rgbdflow_icp_tracker STATIC algo/depth_tracker.cpp)
target_link_libraries(rgbdflow_icp_tracker PUBLIC rgbdflow_icp_algo rgbdflow_vdb_algo)
set_target_properties(rgbdflow_icp_tracker PROPERTIES POSITION_INDEPENDENT_CODE ON)
rgbdflow_set_warnings(rgbdflow_icp_tracker)

rgbdflow_add_node(NAME icp SOURCES icp_node.cpp LIBS rgbdflow::payloads rgbdflow_icp_tracker ${icp_pcl})
