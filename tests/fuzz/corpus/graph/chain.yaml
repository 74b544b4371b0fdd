graph: chain
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, frames: 10, depth_max_m: 3.0, seed: 7, rate_hz: 30 }
  sift:
    type: sift
    parallel: 2
    inputs: { frame: camera.frame }
    params: { n_features: 800, upright: true, sigmas: [1.0, 1.6, 2.4] }
  match:
    type: matcher
    inputs:
      keypoints: { from: sift.keypoints, queue: 8, policy: block }
      frame: { from: camera.frame, queue: 2, policy: drop_oldest }
    params: { ratio: 0.7, mode: wta }
  out:
    type: trajectory_writer
    inputs: { in: match.matches, pose: { from: match.pose, policy: latest } }
    params: { path: out.txt }
