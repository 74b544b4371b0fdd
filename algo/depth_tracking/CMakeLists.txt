# Depth camera tracking: projective point-to-plane ICP on a depth pyramid (Eigen), the
# DepthTracker (frame / keyframe / TSDF model reference, validation, counted
# fallbacks) and the PCL GICP option. PCL is confined to src/pcl_registration.cpp: its
# headers cost ~16 s / 1 GB per translation unit and drag VTK include paths.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
find_package(PCL 1.13 QUIET COMPONENTS common kdtree search registration filters)
set(sources src/projective_icp.cpp src/depth_tracker.cpp)
if(PCL_FOUND)
  list(APPEND sources src/pcl_registration.cpp)
else()
  message(STATUS "depth_tracking: PCL not found, method 'gicp' disabled")
endif()
rgbdflow_add_algo(NAME depth_tracking SOURCES ${sources}
  DEPS rgbdflow::types rgbdflow_tsdf Eigen3::Eigen opencv_core)
if(PCL_FOUND)
  # PCL's include paths (as system headers) and definitions for that one file only.
  set(pcl_flags ${PCL_DEFINITIONS})
  foreach(d ${PCL_INCLUDE_DIRS})
    if(NOT d IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)  # -isystem /usr/include breaks #include_next
      list(APPEND pcl_flags -isystem${d})
    endif()
  endforeach()
  set_source_files_properties(src/pcl_registration.cpp PROPERTIES COMPILE_OPTIONS "${pcl_flags}")
  target_link_libraries(rgbdflow_depth_tracking PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(rgbdflow_depth_tracking PUBLIC RGBDFLOW_HAVE_PCL=1)
endif()
