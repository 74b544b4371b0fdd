# vdb_fusion: the first 20 frames of the synthetic room fused at their ground-truth
# poses into a 2 cm TSDF (=> <out>/map.vdb, mesh.ply, preview.png).
#
#   rgbdflow run nodes/vdb_fusion/example.yaml --out /tmp/vdb_fusion
graph: vdb_fusion_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 20, path_frames: 0, depth_max_m: 3.0, seed: 7 }
  fuse:
    type: vdb_fusion
    inputs: { frame: camera.frame }
    params: { pose_source: ground_truth, voxel_m: 0.02, truncation_m: 0.08, depth_max_m: 3.0 }
