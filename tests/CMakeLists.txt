# Test tiers: graph/ (runtime), nodes/ (one folder per area, through the harness),
# integration (whole graphs), bench/ (benchmark programs, not run by ctest).

# rgbdflow_add_gtest(NAME <name> SOURCES <files...> [LIBS <targets...>] [LABELS <labels...>])
function(rgbdflow_add_gtest)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE rgbdflow_graph GTest::gtest GTest::gtest_main ${ARG_LIBS})
  rgbdflow_set_warnings(${ARG_NAME})
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "RGBDFLOW_TEST_DATA=${PROJECT_SOURCE_DIR}/../shared/data;RGBDFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(ARG_LABELS)
    set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# Folders with a CMakeLists.txt under nodes/, integration/ and bench/ are added.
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
# The docs as a reference (tools/check_docs, no build needed): no lab-notebook lines in
# the benchmark reference, no link outside the repository, no broken link.
add_test(NAME docs_reference_test COMMAND ${PROJECT_SOURCE_DIR}/tools/check_docs ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_reference_test PROPERTIES TIMEOUT 60)
if(RGBDFLOW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  rgbdflow_add_subfolders(bench)
endif()
