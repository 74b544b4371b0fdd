# CMake helpers shared by the tree and by out-of-tree node projects
# (installed next to rgbdflowConfig.cmake).

# rgbdflow_set_warnings(target): the one place warnings are configured.
function(rgbdflow_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(RGBDFLOW_WERROR)
    # GCC 12 false positives inside Eigen/OpenCV headers are not ours to fix.
    target_compile_options(${target} PRIVATE -Werror -Wno-error=array-bounds
      -Wno-error=maybe-uninitialized -Wno-error=stringop-overflow)
  endif()
endfunction()

# rgbdflow_add_node(NAME <type> SOURCES <files...> [LIBS <targets...>] [INCLUDES <dirs...>])
# Turns one node folder into one shared object, rgbdflow_node_<type>.so, in the
# plugin directory the loader searches. The node's algo/ folder, if any, goes in as
# an include directory.
function(rgbdflow_add_node)
  cmake_parse_arguments(ARG "" "NAME;KIND" "SOURCES;LIBS;INCLUDES" ${ARGN})
  if(NOT ARG_NAME)
    message(FATAL_ERROR "rgbdflow_add_node: NAME is required")
  endif()
  if(NOT ARG_KIND)
    set(ARG_KIND node)
  endif()
  set(target rgbdflow_${ARG_KIND}_${ARG_NAME})
  add_library(${target} MODULE ${ARG_SOURCES})
  set_property(GLOBAL APPEND PROPERTY RGBDFLOW_PLUGIN_TARGETS ${target})  # every plugin of the build
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target})
  # The node SDK only: a plugin never depends on the runtime (loader, executor).
  if(TARGET rgbdflow_node)
    target_link_libraries(${target} PRIVATE rgbdflow_node ${ARG_LIBS})
  else()
    target_link_libraries(${target} PRIVATE rgbdflow::node ${ARG_LIBS})
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${ARG_INCLUDES})
  if(RGBDFLOW_BUILD_PLUGIN_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RGBDFLOW_BUILD_PLUGIN_DIR})
  endif()
  if(RGBDFLOW_INSTALL_PLUGIN_DIR)
    install(TARGETS ${target} LIBRARY DESTINATION ${RGBDFLOW_INSTALL_PLUGIN_DIR})
  endif()
  rgbdflow_set_warnings(${target})
  set(RGBDFLOW_LAST_NODE_TARGET ${target} PARENT_SCOPE)
endfunction()
