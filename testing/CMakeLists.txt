# The node test harness (rgbdflow/graph/harness.hpp, rgbdflow::harness): one node
# through its real plugin, single-threaded, for the tests of node types in and out of
# this tree. A tool for tests, not part of the runtime; it aligns inputs with the
# executor's own code (graph/src/align.hpp, exported by librgbdflow_graph).
add_library(rgbdflow_harness SHARED src/harness.cpp)
add_library(rgbdflow::harness ALIAS rgbdflow_harness)
set_target_properties(rgbdflow_harness PROPERTIES EXPORT_NAME harness OUTPUT_NAME rgbdflow_harness
  VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
target_include_directories(rgbdflow_harness PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(rgbdflow_harness PRIVATE ${PROJECT_SOURCE_DIR}/graph/src)
target_link_libraries(rgbdflow_harness PUBLIC rgbdflow_graph)
rgbdflow_set_warnings(rgbdflow_harness)
install(TARGETS rgbdflow_harness EXPORT rgbdflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
