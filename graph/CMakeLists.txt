# The runtime library, librgbdflow_graph.so (rgbdflow::graph): the graph-file front
# end and its checks, and the executor. Over the node host (host/: plugin loader,
# input joins) and the node SDK (sdk/).
rgbdflow_add_public_library(rgbdflow_graph graph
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
  src/graph_def.cpp
)
target_link_libraries(rgbdflow_graph PUBLIC rgbdflow_host rgbdflow_node
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json valijson)
target_compile_definitions(rgbdflow_graph PRIVATE
  RGBDFLOW_SCHEMA_FILE="${PROJECT_SOURCE_DIR}/schemas/graph.schema.json"
  RGBDFLOW_INSTALL_SCHEMA_FILE="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/rgbdflow/schemas/graph.schema.json")
