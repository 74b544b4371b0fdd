# box_measure: box dimensioning on a static platform (algorithm: algo/box).
rgbdflow_add_node(NAME box_measure SOURCES box_measure_node.cpp LIBS rgbdflow::payloads rgbdflow_box)
rgbdflow_add_node_test(SOURCES box_measure_test.cpp LIBS rgbdflow_synthetic)
