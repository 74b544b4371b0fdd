# The `rgbdflow` command-line tool.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/rgbdflow/CMakeLists.txt)
  add_subdirectory(rgbdflow)
endif()
