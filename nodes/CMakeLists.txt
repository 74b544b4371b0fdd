# Every folder with a CMakeLists.txt is one node plugin (rgbdflow_add_node).
# RGBDFLOW_NODES restricts the build to a list of folders (default: all); what
# several nodes share lives in algorithm libraries (algo/), always built.
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child ${children})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    if(RGBDFLOW_NODES AND NOT child IN_LIST RGBDFLOW_NODES)
      continue()
    endif()
    add_subdirectory(${child})
  endif()
endforeach()
