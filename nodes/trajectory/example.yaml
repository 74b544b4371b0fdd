# trajectory: eq. 11 from synthetic keyframes with the ground truth standing in for ICP; writes ate.md into --out.
#
#   rgbdflow run nodes/trajectory/example.yaml --out out/
graph: trajectory_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 9, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  sift:
    type: sift
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs: { features: sift.features }
    params: { keyframe_max_gap: 4, keyframe_share: 0.05 }
  motion:
    type: five_point
    inputs: { matches: match.matches }
  tri:
    type: triangulation
    inputs: { inliers: motion.inliers, pose: motion.pose }
  pauta:
    type: pauta
    align: any
    inputs: { tie_points: tri.tie_points, frame: camera.frame }
  besl:
    type: besl
    inputs: { tie_points: pauta.tie_points, scale: pauta.scale }
  trajectory:
    type: trajectory
    align: any
    inputs: { pose: gt.pose, tie_points: tri.tie_points, registration: besl.registration, frame: camera.frame }
  ate:
    type: ate
    align: any
    inputs: { reference: gt.pose, pose: trajectory.pose, final: trajectory.final_pose }
