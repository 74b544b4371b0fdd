# synthetic_rgbd: the embedded default dataset (procedural RGB-D scenes with exact
# ground truth); scenes, renderer and sensor model in rgbdflow_synthetic (algo/synthetic).
rgbdflow_add_node(NAME synthetic_rgbd SOURCES synthetic_rgbd_node.cpp LIBS rgbdflow::payloads rgbdflow_synthetic rgbdflow_io)
rgbdflow_add_node_test(SOURCES synthetic_rgbd_test.cpp LIBS rgbdflow_synthetic)
