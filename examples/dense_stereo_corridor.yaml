# Dense stereo from colour beyond the depth range: the synthetic corridor with depth
# limited to 3 m, plane-sweep stereo between keyframes (dense_stereo) and one OpenVDB
# map holding the sensor depth and, beyond 3 m only, the stereo depth weighted by its
# uncertainty. Poses: ground truth here (gt_pose), to show the stereo alone, so the
# pair refinement is off; the enhanced-mapping job's `stereo` takes `trajectory.pose`
# and `sift.features` and refines each pair first.
#
#   camera ─┬─► gt ── pose ──┬──► stereo ── depth ──┐
#           ├────── frame ───┘                     ▼
#           └────── frame ─────────────────────► fuse  (=> map.vdb, mesh.ply, preview.png)
#
#   rgbdflow run examples/dense_stereo_corridor.yaml --out /tmp/corridor_stereo
#   rgbdflow run examples/dense_stereo_corridor.yaml --out /tmp/c --set camera.frames=100
graph: dense_stereo_corridor
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  stereo:
    type: dense_stereo
    inputs: { frame: { from: camera.frame, queue: 8 }, pose: gt.pose }
    params: { min_depth_m: 2.5, max_depth_m: 8.0, refine: false }  # exact poses: nothing to refine
  fuse:
    type: vdb_fusion
    inputs:
      frame: { from: camera.frame, queue: 8 }
      pose: gt.pose
      stereo: stereo.depth
    params: { voxel_m: 0.02, truncation_m: 0.08, depth_max_m: 3.0, stereo_far_m: 8.0 }
