# ate: the ATE of a trajectory against the ground truth (here the ground truth itself: 0 mm); writes ate.md into --out.
#
#   rgbdflow run nodes/ate/example.yaml --out out/
graph: ate_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 9, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  ate:
    type: ate
    align: any
    inputs: { reference: gt.pose, pose: gt.pose }
