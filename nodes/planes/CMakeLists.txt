# planes: AHC plane extraction on the depth image (algorithm: algo/planes).
rgbdflow_add_node(NAME planes SOURCES planes_node.cpp LIBS rgbdflow::payloads rgbdflow_planes)
rgbdflow_add_node_test(SOURCES planes_test.cpp LIBS rgbdflow_synthetic opencv_imgproc)
