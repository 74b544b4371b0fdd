# gt_pose: the ground-truth pose each synthetic frame carries, as PoseStamped, written
# as a TUM trajectory (=> <out>/room_gt.txt).
#   rgbdflow run nodes/gt_pose/example.yaml --out /tmp/run
graph: gt_pose_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 30, width: 160, height: 120, color_width: 160, color_height: 120 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: room_gt.txt }
