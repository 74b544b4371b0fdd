# Box dimensioning end to end: synthetic_rgbd (boxes scene) -> box_measure -> box_log
# through the real plugins, and examples/box_dimensioning.yaml through the CLI.
rgbdflow_requires_nodes(synthetic_rgbd box_measure box_log)
rgbdflow_add_gtest(NAME integration_box_test SOURCES box_line_test.cpp LIBS rgbdflow::payloads LABELS integration)
add_dependencies(integration_box_test ${required_node_targets})

# Graph tier: the example at a small resolution (5 mixed cycles: single, pair, single,
# border, single); the log must hold them in order.
if(TARGET rgbdflow)
  set(box_out ${CMAKE_CURRENT_BINARY_DIR}/box_graph_out)
  add_test(NAME box_graph_example COMMAND sh -c
    "rm -rf ${box_out} && $<TARGET_FILE:rgbdflow> run -q ${PROJECT_SOURCE_DIR}/examples/box_dimensioning.yaml \
     --set camera.frames=120 --set camera.width=320 --set camera.height=180 --set camera.color_width=480 \
     --set camera.color_height=270 --set camera.box_empty_frames=6 --set camera.box_move_frames=4 \
     --set camera.box_still_frames=10 --set measure.still_time_s=0.2 --set measure.min_object_px=100 \
     -o ${box_out} && cat ${box_out}/boxes.csv")
  set_tests_properties(box_graph_example PROPERTIES TIMEOUT 120 LABELS integration
    PASS_REGULAR_EXPRESSION "0,[0-9]+,[0-9.]+,ok,.*1,[0-9]+,[0-9.]+,multiple_objects,.*2,[0-9]+,[0-9.]+,ok,.*3,[0-9]+,[0-9.]+,touching_border,.*4,[0-9]+,[0-9.]+,ok,")
endif()
