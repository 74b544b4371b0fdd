# triangulation: tie points of synthetic keyframe pairs; writes sfm_points.ply into --out.
#
#   rgbdflow run nodes/triangulation/example.yaml --out out/
graph: triangulation_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 9, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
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
  sfm_cloud:
    type: ply_writer
    inputs: { cloud: tri.cloud }
    params: { file: sfm_points.ply, accumulate: true }
