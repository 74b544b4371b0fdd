# TSDF fusion of the synthetic room on OpenVDB with ground-truth poses (the frames
# carry T_world_camera_gt; `pose_source: ground_truth` says to use it).
#
#   camera --frame--> fuse  (=> <out>/map.vdb, mesh.ply, preview.png)
#
#   rgbdflow run examples/vdb_fusion_room.yaml --out /tmp/room
#   rgbdflow run examples/vdb_fusion_room.yaml --out /tmp/room --set fuse.mode=wta
#   vdb_print /tmp/room/map.vdb
graph: vdb_fusion_room
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 120, depth_max_m: 3.0, seed: 7 }
  fuse:
    type: vdb_fusion
    inputs: { frame: camera.frame }
    params: { pose_source: ground_truth, voxel_m: 0.01, truncation_m: 0.04, mode: weighted, depth_max_m: 3.0 }
