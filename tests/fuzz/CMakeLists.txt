# Fuzz targets of the reliability suite: the graph loader, the TUM text readers and
# the PLY reader. With RGBDFLOW_FUZZ=ON (clang; see tools/check and docs) they are
# libFuzzer binaries under ASan + UBSan; otherwise each is linked with a replay main
# and ctest runs it over its seed corpus (checked-in seeds, the examples, generated
# PLY files), so every fixed finding stays a regression test in the normal build.
if(NOT TARGET rgbdflow_graph OR NOT TARGET rgbdflow_io)
  return()
endif()
set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated-seeds)
file(MAKE_DIRECTORY ${generated})

add_executable(fuzz_make_seeds fuzz_make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE rgbdflow_io)
rgbdflow_set_warnings(fuzz_make_seeds)

foreach(t graph_loader tum_reader ply_reader)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE rgbdflow_graph rgbdflow_io)
  rgbdflow_set_warnings(fuzz_${t})
  if(RGBDFLOW_FUZZ)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${t} PRIVATE fuzz_replay_main.cpp)
  endif()
endforeach()

if(NOT RGBDFLOW_FUZZ AND RGBDFLOW_BUILD_TESTS)
  add_test(NAME fuzz_seeds COMMAND fuzz_make_seeds ${generated})
  set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  add_test(NAME fuzz_graph_loader_replay COMMAND fuzz_graph_loader ${seeds}/graph ${PROJECT_SOURCE_DIR}/examples)
  add_test(NAME fuzz_tum_reader_replay
    COMMAND fuzz_tum_reader ${seeds}/tum ${PROJECT_SOURCE_DIR}/algo/eval/tests/vectors)
  add_test(NAME fuzz_ply_reader_replay COMMAND fuzz_ply_reader ${seeds}/ply ${generated})
  set_tests_properties(fuzz_ply_reader_replay PROPERTIES FIXTURES_REQUIRED fuzz_seeds)
endif()
