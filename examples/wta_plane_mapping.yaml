# Winner-take-all mapping on the synthetic room with a share of motion-blurred frames
# and a share of frames with noisy depth (sigma x3, sharp colour): planes are extracted
# from every depth frame (AHC), wta_scorer rates each frame (spectral sharpness, plane
# flatness = area / depth error, fitness against the global WTA plane map), gates the
# blurred frames (sharpness) and the noisy ones (flatness), and feeds the quality into
# vdb_fusion in `wta` mode (each voxel keeps its best-scored observation instead of the
# average); plane_odometry tracks the camera from matched planes, with SIFT keypoints
# lying on the planes where fewer than three independent planes are seen, skipping
# gated frames.
#
#   synthetic_rgbd --frame--> planes --planes--> plane_odometry --pose--> trajectory_writer
#        |  \  \                |                   ^      ^
#        |   \  '--> sift ------+-------features----'      | quality
#        |    gt_pose --pose--. '--planes--.               |
#        '--frame------------ wta_scorer --+---------------'
#                                 |  frame (not gated) + quality
#                                 '--> vdb_fusion (mode wta, gt poses) --> map.vdb, mesh.ply
#                                 '--map_cloud--> ply_writer (plane_map.ply)
#
#   rgbdflow run examples/wta_plane_mapping.yaml -o out/wta
graph: wta_plane_mapping
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 120, blur_share: 0.3, blur_px: 10, noisy_share: 0.15, noisy_scale: 3, seed: 3 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  planes:
    type: planes
    inputs: { frame: camera.frame }
  sift:
    type: sift
    inputs: { frame: camera.frame }
  score:
    type: wta_scorer
    inputs: { frame: camera.frame, planes: planes.planes, pose: gt.pose }
    params: { min_sharpness_ratio: 0.85, min_flatness_ratio: 0.5, history: 15 }
  odom:
    type: plane_odometry
    inputs: { planes: planes.planes, quality: score.quality, features: sift.features }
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
