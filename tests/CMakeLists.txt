# Tests that are not one node's or one algorithm library's (those live beside their
# code, nodes/<type>/ and algo/<lib>/tests/): graph/ (runtime), integration (whole
# graphs), reliability, fuzz.

# Folders with a CMakeLists.txt under nodes/ and integration/ are added.
function(rgbdflow_add_subfolders dir)
  file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    if(RGBDFLOW_NODES AND NOT child IN_LIST RGBDFLOW_NODES)
      continue()
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

add_subdirectory(graph)
rgbdflow_add_subfolders(nodes)
rgbdflow_add_subfolders(integration)
add_subdirectory(reliability)
add_subdirectory(fuzz)
