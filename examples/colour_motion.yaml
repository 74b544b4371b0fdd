# Colour motion alone (section 3.3 of the enhanced-mapping method): SIFT -> FLANN
# matching against keyframes -> five-point USAC + LM (relative poses up to scale) ->
# triangulation of the inlier tie points, paired with depth points (eq. 1).
#
#   rgbdflow run examples/colour_motion.yaml --out out/
#   rgbdflow run examples/colour_motion.yaml --out out/ --set camera.max_frames=40   # first 40 frames
#
# Writes into --out: sfm_points.ply (every keyframe pair's SFM points, coloured, in
# the SFM frame of their chain).
#
#   camera ──► sift (x2) ──► match ──► motion ──► tri ──► sfm_cloud
#                                       (pose, inliers)   (tie_points for pauta/besl)
graph: colour_motion
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 120, depth_max_m: 3.0, seed: 7 }
  sift:
    type: sift
    parallel: 2
    inputs: { frame: camera.frame }
    params: { n_features: 0, contrast_threshold: 0.04 }
  match:
    type: matcher
    inputs:
      features: { from: sift.features, queue: 8, policy: block }
    params: { algorithm: flann, ratio: 0.8, mutual: true, keyframe_share: 0.7 }
  motion:
    type: five_point
    inputs: { matches: match.matches }
    params: { method: usac_accurate, threshold_px: 1.0, refine: true }
  tri:
    type: triangulation
    inputs: { inliers: motion.inliers, pose: motion.pose }
    params: { sfm_frame: chained }
  sfm_cloud:
    type: ply_writer
    inputs: { cloud: tri.cloud }
    params: { file: sfm_points.ply, accumulate: true }
