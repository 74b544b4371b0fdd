# trajectory_writer: the room's ground-truth poses stamped with the message header
# (index / fps) as a TUM file (=> <out>/trajectory/room_gt.txt).
#   rgbdflow run nodes/trajectory_writer/example.yaml --out /tmp/run
graph: trajectory_writer_example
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
    params: { file: trajectory/room_gt.txt, stamp: header }
