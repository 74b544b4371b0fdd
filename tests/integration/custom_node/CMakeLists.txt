# Installs this build into a scratch prefix, builds examples/custom_node against it
# with find_package(rgbdflow), and loads the result with the installed CLI.
if(TARGET rgbdflow)
  add_test(NAME custom_node_out_of_tree
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/custom_node
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
  set_tests_properties(custom_node_out_of_tree PROPERTIES TIMEOUT 600)
endif()
