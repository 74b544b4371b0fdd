# plane_boundary: plane boundaries refined on colour line segments (algorithm: algo/planes).
rgbdflow_add_node(NAME plane_boundary SOURCES plane_boundary_node.cpp LIBS rgbdflow::payloads rgbdflow_planes)
rgbdflow_add_node_test(SOURCES plane_boundary_test.cpp LIBS rgbdflow_planes rgbdflow_synthetic)
