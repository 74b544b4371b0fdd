# planes: AHC planes of 20 synthetic room frames (320x240), tracked from frame to frame
# by plane_odometry; the camera trajectory goes to <out>/trajectory_planes.txt.
#   rgbdflow run nodes/planes/example.yaml --out /tmp/planes
graph: planes_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 20, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
  planes:
    type: planes
    inputs: { frame: camera.frame }
    params: { block_px: 8, min_inliers: 400 }
  odom:
    type: plane_odometry
    inputs: { planes: planes.planes }
  traj:
    type: trajectory_writer
    inputs: { pose: odom.pose }
    params: { file: trajectory_planes.txt }
