# Tests that are not one node's or one algorithm library's (those live beside their
# code, nodes/<type>/ and algo/<lib>/tests/): graph/ (runtime), integration (whole
# graphs), reliability, fuzz.

# Folders with a CMakeLists.txt under integration/ are added; each says which node
# types it needs (rgbdflow_requires_nodes), so a subset build (RGBDFLOW_NODES) names
# the tests it leaves out.
function(rgbdflow_add_subfolders dir)
  file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

add_subdirectory(graph)
rgbdflow_add_subfolders(integration)
add_subdirectory(reliability)
add_subdirectory(fuzz)
# The docs as a reference (tools/check_docs, no build needed): no lab-notebook lines in
# the benchmark reference, no link outside the repository, no broken link.
add_test(NAME docs_reference_test COMMAND ${PROJECT_SOURCE_DIR}/tools/check_docs ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_reference_test PROPERTIES TIMEOUT 60)
# The layout rules (tools/check_layout, no build needed): thin adapters with bound
# parameters, no node folder reaching into another, algorithms without the runtime,
# the runtime in small files, a test and an example in every node folder.
add_test(NAME layout_test COMMAND ${PROJECT_SOURCE_DIR}/tools/check_layout ${PROJECT_SOURCE_DIR})
set_tests_properties(layout_test PROPERTIES TIMEOUT 60)
