# The runtime library, librgbdflow_graph.so (rgbdflow::graph): the plugin loader, the
# graph-file front end and its checks, and the executor. Over the node SDK (sdk/).
add_library(rgbdflow_graph SHARED
  src/plugin_loader.cpp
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
  src/align.cpp
  src/graph_def.cpp
)
add_library(rgbdflow::graph ALIAS rgbdflow_graph)
set_target_properties(rgbdflow_graph PROPERTIES EXPORT_NAME graph OUTPUT_NAME rgbdflow_graph
  VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
target_include_directories(rgbdflow_graph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rgbdflow_graph PUBLIC cxx_std_20)
target_link_libraries(rgbdflow_graph PUBLIC rgbdflow_node ${CMAKE_DL_LIBS}
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json valijson)
target_compile_definitions(rgbdflow_graph PRIVATE
  RGBDFLOW_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${RGBDFLOW_INSTALL_PLUGIN_DIR}"
  RGBDFLOW_SCHEMA_FILE="${PROJECT_SOURCE_DIR}/schemas/graph.schema.json"
  RGBDFLOW_INSTALL_SCHEMA_FILE="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/rgbdflow/schemas/graph.schema.json")
rgbdflow_set_warnings(rgbdflow_graph)
install(TARGETS rgbdflow_graph EXPORT rgbdflowTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
