# dense_stereo: far-field depth from colour along the synthetic corridor (ground-truth
# poses), fused beyond the 3 m sensor range by vdb_fusion (=> <out>/map.vdb, mesh.ply).
#
#   rgbdflow run nodes/dense_stereo/example.yaml --out /tmp/dense_stereo
graph: dense_stereo_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, frames: 60, path_frames: 0, depth_max_m: 3.0, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  stereo:
    type: dense_stereo
    inputs: { frame: { from: camera.frame, queue: 8 }, pose: gt.pose }
    params: { min_depth_m: 2.5, max_depth_m: 8.0, refine: false }  # exact poses: nothing to refine
  fuse:
    type: vdb_fusion
    inputs: { frame: { from: camera.frame, queue: 8 }, pose: gt.pose, stereo: stereo.depth }
    params: { voxel_m: 0.04, truncation_m: 0.16, depth_max_m: 3.0, stereo_far_m: 8.0, preview_file: "" }
