# Builds examples/custom_node with find_package(rgbdflow) against this build tree and
# against a scratch install prefix, and loads the result with the matching CLI.
if(TARGET rgbdflow)
  add_test(NAME custom_node_out_of_tree
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/custom_node
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
      -DRGBDFLOW_SOURCE=${PROJECT_SOURCE_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
  set_tests_properties(custom_node_out_of_tree PROPERTIES TIMEOUT 600)
endif()
