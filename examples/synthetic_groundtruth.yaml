# The embedded default dataset on its own: render a synthetic scene (no files needed)
# and write its exact ground-truth trajectory in TUM format.
#
#   rgbdflow run examples/synthetic_groundtruth.yaml --out out/
#   rgbdflow run examples/synthetic_groundtruth.yaml --out out/ --set camera.scene=room
#
#   camera (synthetic_rgbd) ──frame──► gt (gt_pose) ──pose──► writer ──► groundtruth.txt
#
# Scenes: corridor (300 frames, 26.5 m, depth limited to 3 m while colour sees the whole
# corridor), room (240 frames, meeting room), boxes (production line, 1280x720 depth,
# 1920x1080 colour, per-frame box truth on camera.truth).
graph: synthetic_groundtruth
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  writer:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: groundtruth.txt }
