# The node SDK, librgbdflow_node.so (rgbdflow::node): what a node or extension plugin
# compiles and links against. Messages, the node API (ports, parameters bound to
# options structs, traits, Context), errors, warnings, the extension API and metrics
# snapshots, and the Registry plugins register into. Plugins link this library only;
# the runtime (graph/) links it too and adds the loader and the executor.
add_library(rgbdflow_node SHARED
  src/error.cpp
  src/message.cpp
  src/log.cpp
  src/params.cpp
  src/spec.cpp
  src/registry.cpp
)
add_library(rgbdflow::node ALIAS rgbdflow_node)
set_target_properties(rgbdflow_node PROPERTIES EXPORT_NAME node OUTPUT_NAME rgbdflow_node
  VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
target_include_directories(rgbdflow_node PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rgbdflow_node PUBLIC cxx_std_20)
target_link_libraries(rgbdflow_node PUBLIC Threads::Threads)
rgbdflow_set_warnings(rgbdflow_node)
install(TARGETS rgbdflow_node EXPORT rgbdflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(payloads)
