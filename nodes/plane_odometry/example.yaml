# plane_odometry: 20 synthetic room frames, camera motion from matched planes with SIFT
# keypoints on the planes where fewer than three independent planes are seen; estimate
# and ground truth as TUM files (<out>/trajectory_planes.txt, <out>/trajectory_gt.txt).
#   rgbdflow run nodes/plane_odometry/example.yaml --out /tmp/plane_odometry
graph: plane_odometry_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 20, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  planes:
    type: planes
    inputs: { frame: camera.frame }
    params: { block_px: 8, min_inliers: 400 }
  sift:
    type: sift
    inputs: { frame: camera.frame }
  odom:
    type: plane_odometry
    inputs: { planes: planes.planes, features: sift.features }
  traj:
    type: trajectory_writer
    inputs: { pose: odom.pose }
    params: { file: trajectory_planes.txt }
  traj_gt:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: trajectory_gt.txt }
