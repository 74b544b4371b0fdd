# wta_scorer: 20 synthetic room frames, a third of them motion-blurred; each frame is
# scored (sharpness, flatness, fitness), the blurred ones are gated, and the planes of
# the others under ground-truth poses build the WTA plane map (<out>/plane_map.ply).
#   rgbdflow run nodes/wta_scorer/example.yaml --out /tmp/wta_scorer
graph: wta_scorer_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 20, width: 320, height: 240, color_width: 320, color_height: 240,
              blur_share: 0.3, blur_px: 10, seed: 3 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  planes:
    type: planes
    inputs: { frame: camera.frame }
    params: { block_px: 8, min_inliers: 400 }
  score:
    type: wta_scorer
    inputs: { frame: camera.frame, planes: planes.planes, pose: gt.pose }
    params: { min_sharpness_ratio: 0.85 }
  plane_map:
    type: ply_writer
    inputs: { cloud: score.map_cloud }
    params: { file: plane_map.ply }
