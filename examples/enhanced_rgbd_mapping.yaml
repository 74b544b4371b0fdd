# The enhanced RGB-D mapping method as one graph: colour motion (SIFT -> FLANN
# matching -> five-point RANSAC + LM, relative poses up to scale -> triangulation),
# depth alignment (ICP), global scale by point-pair distance ratios and the Pauta
# 3-sigma rule (eqs. 3-5), Besl-McKay registration with threshold rejection
# (eqs. 6-7), the absolute trajectory of every frame (eq. 11).
#
#   rgbdflow run examples/enhanced_rgbd_mapping.yaml --out out/
#   rgbdflow eval --gt out/groundtruth.txt --est out/trajectory.txt --plot out/ate.png
# (the run ends by printing the ATE of all three trajectories; ate.md has the table).
# Real recordings (TUM layout): examples/enhanced_rgbd_mapping_tum.yaml.
#
# Default input: the synthetic corridor (300 frames, ~26 m), depth limited to 3 m so
# that colour sees beyond depth. Short run, the first 40 frames of the same sequence:
#   rgbdflow run examples/enhanced_rgbd_mapping.yaml --out out/ --set camera.max_frames=40
# Writes into --out: trajectory.txt (TUM, streaming), trajectory_final.txt (every frame
# again with the final registrations, at the end), trajectory_icp.txt (the depth-only
# trajectory), groundtruth.txt, ate.md, registration.json + registration.md (Table 2),
# trajectory.json + trajectory.md (the pose graph's edges and refusals), loop_closure.json +
# loop_closure.md (the loop candidates), sfm_points_beyond_depth.ply, depth_points.ply,
# and the map (sensor depth within 3 m, SFM points and dense stereo beyond), fused again
# at the final poses at the end: map.vdb, mesh.ply, preview.png.
#
#   camera ─► sift ─► match ─► motion ─► tri ─► pauta ─► besl ─► report
#     │                          ▲        │                 │
#     ├─► icp ── relative ───────┘        └────────┐        │
#     │    └──── pose ─────────────────────────► trajectory ◄┘ ─► trajectory.txt, PLYs
#     └─────────────────────────────────────────────┘ (frames: depth cloud, extrinsics)
#   match ─► loops (loop closures between keyframes) ─► trajectory
#   camera + trajectory.pose + sift.features ─► stereo (dense depth beyond 3 m) ─► fuse
graph: enhanced_rgbd_mapping
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }

  # Depth: frame-to-keyframe tracking (projective point-to-plane ICP against the last
  # keyframe; `reference: model` tracks against a ray-cast of a TSDF the node fuses
  # itself, `frame` against the previous frame; rejected alignments fall back to
  # frame-to-frame, then to the constant-velocity prediction, each counted), anchored at
  # the first frame's ground truth so that the output is directly comparable with
  # groundtruth.txt.
  icp:
    type: icp
    inputs: { frame: camera.frame }
    params: { method: projective, reference: keyframe, anchor: ground_truth }

  # Colour: relative motion up to scale (section 3.3). SIFT detects on every second
  # frame only (stride 2; the matcher makes its keyframes of those): ~half the CPU of
  # SIFT and matching at the same registration error (docs/benchmarks/main-job.md).
  sift:
    type: sift
    parallel: 2
    inputs: { frame: camera.frame }
    params: { stride: 2 }
  match:
    type: matcher
    inputs:
      features: { from: sift.features, queue: 8, policy: block }
    # One randomised kd-tree (the matcher's default is 4): 40 % less matching CPU at the
    # same registration error (docs/benchmarks/main-job.md).
    params: { kd_trees: 1 }
  motion:
    type: five_point
    inputs: { matches: match.matches, prior: icp.relative }
  tri:
    type: triangulation
    inputs: { inliers: motion.inliers, pose: motion.pose }
    params: { sfm_frame: chained }

  # Scale (section 3.4.2), registration (3.4.3), absolute trajectory (3.4.4).
  pauta:
    type: pauta
    align: any
    inputs:
      tie_points: tri.tie_points
      frame: { from: camera.frame, queue: 16 }
    params: { window: 0, num_ratios: 8000, seed: 1 }
  besl:
    type: besl
    inputs: { tie_points: pauta.tie_points, scale: pauta.scale }
    params: { thresholds_m: [0.2, 0.1, 0.05], ransac: true }
  # The keyframe pose graph (depth edges weighted by the ICP information, colour edges
  # between registered SFM keyframes that agree with depth tracking within both
  # uncertainties: their rotation, their translation only on the directions ICP leaves
  # degenerate, their sigmas re-estimated from the final graph's residuals; loop edges,
  # feature edges on those degenerate directions, Cauchy loss): trajectory.final_pose solves
  # it at end of stream. trajectory.pose (streaming, `release: adaptive`): a frame whose
  # depth tracking since the last solved frame observes every translation direction
  # leaves once the colour chain has answered everything up to it (a frame with an answer
  # of its own gets the graph solved over the data up to it, the frames after it follow
  # the ICP motion from there); a frame where ICP is degenerate (along the corridor, where
  # point-to-plane slips) waits for the colour answer covering it and takes the graph
  # solved up to that answer: frames between keyframes follow the ICP motion, corrected
  # towards the next keyframe. `release: covered` always waits, `answered` never
  # (docs/benchmarks/main-job.md, "Live mode"). `streaming: eq11` / `final: eq11` compose
  # by eq. 11 instead.
  trajectory:
    type: trajectory
    align: any
    inputs:
      pose: { from: icp.pose, queue: 16 }
      relative: { from: icp.relative, queue: 16 }
      tie_points: tri.tie_points
      registration: besl.registration
      frame: { from: camera.frame, queue: 16 }
      loops: { from: loops.loop, queue: 16 }
      feature_motion: { from: features.motion, queue: 16 }
    params: { mode: sfm, between_keyframes: bracket, release: adaptive, cloud_voxel_m: 0.02 }
  # Loop closures (algo/loop_closure): each new keyframe of the matcher against the
  # keyframes at least min_gap_frames (60: 2 s) older that look alike, verified in metric
  # 3D (seeded RANSAC on both depths, then ICP that must agree); each closure is a robust
  # loop edge of the final pose graph (`trajectory.streaming_loops: true`: of the
  # streaming solves too). One randomised kd-tree per keyframe (the node's default is 4):
  # a third less CPU; the corridor's closures the same, kitchen-300 one more
  # (docs/benchmarks/main-job.md, "Loop closures").
  loops:
    type: loop_closure
    inputs: { matches: match.matches }
    params: { kd_trees: 1 }
  # Feature motions (algo/sfm): each frame against its colour keyframe from the matched
  # keypoints with depth at both ends (seeded 3-point RANSAC, then Horn). The pose graph
  # takes them as translation edges only along the directions ICP leaves degenerate
  # between the two frames (degenerate_share: the corridor's long axis, where
  # point-to-plane slides); where depth observes every direction they are left out.
  features:
    type: feature_motion
    inputs: { matches: match.matches }

  # Outputs.
  trajectory_out:
    type: trajectory_writer
    inputs: { pose: trajectory.pose }
    params: { file: trajectory.txt }
  final_out:
    type: trajectory_writer
    inputs: { pose: trajectory.final_pose }
    params: { file: trajectory_final.txt }
  icp_out:
    type: trajectory_writer
    inputs: { pose: icp.pose }
    params: { file: trajectory_icp.txt }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  gt_out:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: groundtruth.txt }
  # ATE of the three trajectories against the ground truth, printed at the end.
  ate:
    type: ate
    align: any
    inputs: { reference: gt.pose, pose: trajectory.pose, final: trajectory.final_pose, depth: icp.pose }
  report:
    type: report_writer
    inputs: { report: besl.report }
  # trajectory.json / trajectory.md: the pose graph's edges, the colour edges the depth
  # consistency gate refused and why, the streaming poses released by the lag bound.
  trajectory_report:
    type: report_writer
    inputs: { report: trajectory.report }
  # loop_closure.json / loop_closure.md: every loop candidate verified and why it was refused.
  loops_report:
    type: report_writer
    inputs: { report: loops.report }
  # feature_motion.json / feature_motion.md: refusals by reason and, with ground truth,
  # the accepted motions' errors against it.
  features_report:
    type: report_writer
    inputs: { report: features.report }
  sfm_ply:
    type: ply_writer
    inputs: { cloud: trajectory.sfm_points }
    params: { file: sfm_points_beyond_depth.ply }
  depth_ply:
    type: ply_writer
    inputs: { cloud: trajectory.depth_points }
    params: { file: depth_points.ply }

  # Dense stereo beyond the depth range (the PMVS role of the method): keyframes every
  # 0.3 m on the streaming poses, each paired with one 1.2-3 m back; the pair's relative
  # pose refined from the two frames' SIFT features (those of `sift`, no second
  # detection), then a plane sweep 2.5-8 m (ZNCC, left-right check). `fuse` takes its
  # depth beyond 3 m only, weighted by its uncertainty, and moves it with its keyframe at
  # the re-integration (docs/benchmarks/stereo.md).
  stereo:
    type: dense_stereo
    inputs:
      frame: { from: camera.frame, queue: 40 }
      pose: trajectory.pose
      features: { from: sift.features, queue: 40 }

  # The map: depth frames at their absolute poses (never at the ground truth) plus the
  # registered colour points and the dense stereo beyond the depth range, in a sparse
  # OpenVDB TSDF; the depth of every second frame (frame_stride 2: consecutive frames at
  # 30 Hz overlap). A frame waits for its pose: `trajectory` emits it up to
  # max_lag_frames (30) later, so the lossless frame queue holds more than that.
  # reintegrate: final keeps each fused frame (lossless 16-bit depth, JPEG colour), each
  # stereo depth map and, once trajectory.final_pose has come at end of stream, fuses
  # them again at the final poses (the pose graph's solution; a stereo map moves with
  # its keyframe) before map.vdb and mesh.ply are written.
  fuse:
    type: vdb_fusion
    inputs:
      frame: { from: camera.frame, queue: 40 }
      pose: trajectory.pose
      final_pose: trajectory.final_pose
      points: trajectory.sfm_points
      stereo: stereo.depth
    params: { voxel_m: 0.02, truncation_m: 0.08, depth_max_m: 3.0, frame_stride: 2, reintegrate: final }
