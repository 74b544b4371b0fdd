# synthetic_rgbd: the embedded default dataset (procedural RGB-D scenes with exact
# ground truth). The renderer is a static library (rgbdflow_synthetic_algo) that the
# tests and benchmarks of other areas link for ground-truth geometry.
add_subdirectory(algo)
rgbdflow_add_node(NAME synthetic_rgbd SOURCES synthetic_rgbd_node.cpp LIBS rgbdflow::payloads rgbdflow_synthetic_algo rgbdflow_io)
