# The `rgbdflow` command-line tool and the plain libraries behind its commands.
foreach(lib calibrate summary)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/rgbdflow/CMakeLists.txt)
  add_subdirectory(rgbdflow)
endif()
