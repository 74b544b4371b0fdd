# gt_pose: the ground truth of synthetic frames, checked by ate (0 mm); writes ate.md into --out.
#
#   rgbdflow run nodes/gt_pose/example.yaml --out out/
graph: gt_pose_example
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
