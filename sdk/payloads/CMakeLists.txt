# Payload registration (rgbdflow/payloads.hpp): the edge names of the plain data
# types of algo/types. Node adapters link it; algorithms link rgbdflow::types only.
add_library(rgbdflow_payloads INTERFACE)
add_library(rgbdflow::payloads ALIAS rgbdflow_payloads)
set_target_properties(rgbdflow_payloads PROPERTIES EXPORT_NAME payloads)
target_include_directories(rgbdflow_payloads INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rgbdflow_payloads INTERFACE rgbdflow_node rgbdflow_types)
install(TARGETS rgbdflow_payloads EXPORT rgbdflowTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
