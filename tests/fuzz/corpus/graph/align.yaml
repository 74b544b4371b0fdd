# alignment by stamp, anchors and aliases, publish and extensions
graph: align_demo
extensions:
  dds: { wait_for_subscribers: 1, wait_timeout_s: 30, queue: 64 }
defaults: &cam
  scene: room
  frames: 5
nodes:
  camera:
    type: synthetic_rgbd
    params: *cam
    publish:
      frame: { topic: rgbdflow/demo/frame, reliability: reliable }
  feat:
    type: sift
    inputs: { frame: camera.frame }
  match:
    type: matcher
    align: { by: stamp, tolerance_s: 0.01 }
    inputs: { keypoints: feat.keypoints, frame: camera.frame }
  sink:
    type: trajectory_writer
    inputs: { in: match.matches }
    params: { path: "${HOME:-/tmp}/x.txt" }
