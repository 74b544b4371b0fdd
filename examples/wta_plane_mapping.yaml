# Winner-take-all mapping on the synthetic room with a share of motion-blurred frames:
# planes are extracted from every depth frame (AHC), wta_scorer rates each frame
# (spectral sharpness, plane flatness, fitness against the global WTA plane map),
# gates the blurred ones and feeds the quality into vdb_fusion in `wta` mode (each
# voxel keeps its best-scored observation instead of the average); plane_odometry
# tracks the camera from matched planes, skipping gated frames.
#
#   synthetic_rgbd --frame--> planes --planes--> plane_odometry --pose--> trajectory_writer
#        |  \                   |                      ^
#        |   gt_pose --pose--.  '--planes--.           | quality
#        '--frame------------ wta_scorer --+-----------'
#                                 |  frame (not gated) + quality
#                                 '--> vdb_fusion (mode wta, gt poses) --> map.vdb, mesh.ply
#                                 '--map_cloud--> ply_writer (plane_map.ply)
#
#   rgbdflow run examples/wta_plane_mapping.yaml -o out/wta
graph: wta_plane_mapping
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 120, blur_share: 0.3, blur_px: 10, seed: 3 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  planes:
    type: planes
    inputs: { frame: camera.frame }
  score:
    type: wta_scorer
    inputs: { frame: camera.frame, planes: planes.planes, pose: gt.pose }
    params: { min_sharpness_ratio: 0.85, history: 15 }
  odom:
    type: plane_odometry
    inputs: { planes: planes.planes, quality: score.quality }
  traj:
    type: trajectory_writer
    inputs: { pose: odom.pose }
    params: { file: trajectory_planes.txt }
  traj_gt:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: trajectory_gt.txt }
  fuse:
    type: vdb_fusion
    inputs: { frame: score.frame, pose: gt.pose, quality: score.quality }
    params: { mode: wta, voxel_m: 0.02, truncation_m: 0.08, preview_file: preview.png }
  plane_map:
    type: ply_writer
    inputs: { cloud: score.map_cloud }
    params: { file: plane_map.ply }
