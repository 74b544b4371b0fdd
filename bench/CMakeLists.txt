# Benchmark programs (not run by ctest), one folder per thing measured. Each prints
# its figures beside its peer's, from the same run, as ratios; docs/benchmarks.md
# gives the command and the current figures of each.
find_package(benchmark REQUIRED)
file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child ${children})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
