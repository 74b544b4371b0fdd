# synthetic_rgbd: the embedded default dataset (procedural RGB-D scenes with exact
# ground truth). The renderer is a static library other areas link for ground truth.
add_subdirectory(algo)
