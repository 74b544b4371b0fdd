# The node host, librgbdflow_host.so (rgbdflow::host): what every host of node plugins
# shares, so that the executor (graph/) and the test harness (testing/) load and join
# alike: the plugin loader (ELF pre-check, dlopen, ABI check, search path) and the input
# joins (align: by seq, by stamp or any). Over the node SDK (sdk/).
rgbdflow_add_public_library(rgbdflow_host host
  src/plugin_loader.cpp
  src/align.cpp
)
target_link_libraries(rgbdflow_host PUBLIC rgbdflow_node ${CMAKE_DL_LIBS})
target_compile_definitions(rgbdflow_host PRIVATE
  RGBDFLOW_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${RGBDFLOW_INSTALL_PLUGIN_DIR}")
