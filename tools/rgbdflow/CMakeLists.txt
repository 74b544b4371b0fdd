# The `rgbdflow` command-line tool (bin/rgbdflow). One cmd_<name>.cpp per group of
# subcommands; CLI11 is linked here only.
find_package(CLI11 REQUIRED)
add_executable(rgbdflow
  main.cpp
  common.cpp
  cmd_graph.cpp
  cmd_nodes.cpp
  cmd_eval.cpp
  cmd_calibrate.cpp
  cmd_monitor.cpp
)
target_link_libraries(rgbdflow PRIVATE rgbdflow_graph rgbdflow_summary CLI11::CLI11 rgbdflow_eval rgbdflow_calib rgbdflow_io)
target_include_directories(rgbdflow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# `monitor` talks DDS through rgbdflow_dds (plugins/dds); without it, a stub says so.
if(TARGET rgbdflow_dds)
  target_link_libraries(rgbdflow PRIVATE rgbdflow_dds)
  target_compile_definitions(rgbdflow PRIVATE RGBDFLOW_HAVE_DDS)
endif()
rgbdflow_set_warnings(rgbdflow)
install(TARGETS rgbdflow EXPORT rgbdflowTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
