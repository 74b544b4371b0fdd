# The main job (examples/enhanced_rgbd_mapping.yaml) on a recorded TUM-layout folder
# (rgb.txt, depth.txt, rgb/, depth/, optional groundtruth.txt and camera.yaml):
#
#   RGBDFLOW_TUM=/path/to/your/sequence rgbdflow run examples/enhanced_rgbd_mapping_tum.yaml --out out/
#
# Without RGBDFLOW_TUM: ../shared/data/kitchen-300. With groundtruth.txt the run ends by
# printing the ATE of trajectory.txt, trajectory_final.txt and trajectory_icp.txt
# (ate.md); without it the trajectories start at the identity, groundtruth.txt stays
# empty and the run says that no ground truth was given. Outputs as in the synthetic
# example. The graph is enhanced_rgbd_mapping.yaml's except for what a recorded Kinect-class
# sensor changes: the depth range is the sensor's, SIFT's pyramid starts at the image's
# own resolution, and there is no dense stereo node (docs/benchmarks/stereo.md: on these
# frames its far-field depths are mostly wrong). Live, at the sensor's rate, add `--set
# camera.rate_hz=30`: each streaming pose leaves once the colour chain has passed its
# frame (docs/benchmarks/main-job.md, "Live mode").
graph: enhanced_rgbd_mapping_tum
nodes:
  camera:
    type: tum_rgbd
    # Kinect v1 depth is specified to 4 m; the synthetic example cuts at 3 m to
    # reproduce the method's premise, a recording keeps what its sensor measured.
    params: { path: "${RGBDFLOW_TUM:-../shared/data/kitchen-300}", depth_max_m: 4.0 }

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

  # Colour: relative motion up to scale (section 3.3).
  sift:
    type: sift
    parallel: 2
    inputs: { frame: camera.frame }
    # Detect on every second frame, as in enhanced_rgbd_mapping.yaml. first_octave 0: the
    # pyramid starts at the image's resolution instead of OpenCV's doubled image. A
    # recorded colour image (Bayer-demosaiced, JPEG-compressed) has no detail at the
    # doubled octave's sub-pixel scale for keypoints to repeat on; on the synthetic scenes,
    # rendered sharp, it has (docs/benchmarks/main-job.md, "SIFT's doubled first octave").
    params: { stride: 2, first_octave: 0 }
  match:
    type: matcher
    inputs:
      features: { from: sift.features, queue: 8, policy: block }
    params: { kd_trees: 1 }  # one kd-tree, as in enhanced_rgbd_mapping.yaml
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
  # it at end of stream. trajectory.pose (streaming, `release: adaptive`, as in the
  # synthetic example): a frame whose depth tracking since the last solved frame observes
  # every translation direction leaves once the colour chain has answered everything up
  # to it; one where ICP is degenerate waits for the colour answer covering it. Here
  # depth observes every direction, so each frame leaves once colour has passed it
  # (docs/benchmarks/main-job.md, "Live mode").
  # `streaming: eq11` / `final: eq11` compose by eq. 11 instead.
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

  # The map: depth frames at their absolute poses plus the registered colour
  # points beyond the depth range, in a sparse OpenVDB TSDF. `trajectory` may hold
  # poses back by up to 30 frames, hence the deep lossless frame queue.
  # reintegrate: final fuses the kept frames again at trajectory.final_pose at the end,
  # as in enhanced_rgbd_mapping.yaml.
  fuse:
    type: vdb_fusion
    inputs:
      frame: { from: camera.frame, queue: 40 }
      pose: trajectory.pose
      final_pose: trajectory.final_pose
      points: trajectory.sfm_points
    params: { voxel_m: 0.02, truncation_m: 0.08, depth_max_m: 3.0, frame_stride: 2, reintegrate: final }
