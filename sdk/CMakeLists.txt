# The node SDK, librgbdflow_node.so (rgbdflow::node): what a node or extension plugin
# compiles and links against. Messages, the node API (ports, parameters bound to
# options structs, traits, Context), errors, warnings, the extension API and metrics
# snapshots, and the Registry plugins register into. Plugins link this library only;
# the runtime (graph/) links it too and adds the loader and the executor.
rgbdflow_add_public_library(rgbdflow_node node
  src/error.cpp
  src/message.cpp
  src/log.cpp
  src/params.cpp
  src/spec.cpp
  src/registry.cpp
)
target_link_libraries(rgbdflow_node PUBLIC Threads::Threads)

add_subdirectory(payloads)
