# The runtime library: messages, node API, registry, plugin loader, YAML loader,
# scheduler, metrics, test harness.
add_library(rgbdflow_graph SHARED
  src/error.cpp
  src/message.cpp
  src/params.cpp
  src/spec.cpp
  src/registry.cpp
  src/yaml_front.cpp
  src/schema.cpp
  src/param_values.cpp
  src/semantic.cpp
  src/loader.cpp
  src/edge.cpp
  src/steps.cpp
  src/worker.cpp
  src/supervisor.cpp
  src/executor.cpp
  src/metrics.cpp
  src/harness.cpp
  src/align.cpp
  src/graph_def.cpp
  src/log.cpp
)
add_library(rgbdflow::graph ALIAS rgbdflow_graph)
set_target_properties(rgbdflow_graph PROPERTIES EXPORT_NAME graph OUTPUT_NAME rgbdflow_graph
  VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
target_include_directories(rgbdflow_graph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rgbdflow_graph PUBLIC cxx_std_20)
target_link_libraries(rgbdflow_graph PUBLIC Threads::Threads ${CMAKE_DL_LIBS}
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json valijson fmt::fmt)
target_compile_definitions(rgbdflow_graph PRIVATE
  RGBDFLOW_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${RGBDFLOW_INSTALL_PLUGIN_DIR}"
  RGBDFLOW_SCHEMA_FILE="${PROJECT_SOURCE_DIR}/schemas/graph.schema.json"
  RGBDFLOW_INSTALL_SCHEMA_FILE="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/rgbdflow/schemas/graph.schema.json")
rgbdflow_set_warnings(rgbdflow_graph)

# Payload registration (rgbdflow/payloads.hpp): the edge names of the plain data
# types of algo/types. Node adapters link it; algorithms link rgbdflow::types only.
add_library(rgbdflow_payloads INTERFACE)
add_library(rgbdflow::payloads ALIAS rgbdflow_payloads)
set_target_properties(rgbdflow_payloads PROPERTIES EXPORT_NAME payloads)
target_include_directories(rgbdflow_payloads INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/payloads/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rgbdflow_payloads INTERFACE rgbdflow_graph rgbdflow_types)

install(TARGETS rgbdflow_graph rgbdflow_payloads EXPORT rgbdflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ payloads/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
