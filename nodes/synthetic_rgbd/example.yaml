# synthetic_rgbd: the corridor at 320x240 with motion blur on a fifth of the frames;
# its exact ground-truth trajectory written as a TUM file (=> <out>/corridor_gt.txt).
#   rgbdflow run nodes/synthetic_rgbd/example.yaml --out /tmp/run
graph: synthetic_rgbd_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, frames: 30, width: 320, height: 240, color_width: 320, color_height: 240,
              blur_share: 0.2, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: corridor_gt.txt }
