# report_writer: the registration report of the colour chain on the synthetic corridor
# (SIFT, matching, five-point motion, triangulation, scale by pauta, registration by
# besl) as JSON and Markdown (=> <out>/reports/<name>.json, <out>/reports/<name>.md).
#   rgbdflow run nodes/report_writer/example.yaml --out /tmp/run
graph: report_writer_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, frames: 40, path_frames: 0, width: 320, height: 240, color_width: 320,
              color_height: 240, seed: 7 }
  sift:
    type: sift
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs: { features: sift.features }
  motion:
    type: five_point
    inputs: { matches: match.matches }
  tri:
    type: triangulation
    inputs: { inliers: motion.inliers, pose: motion.pose }
    params: { sfm_frame: chained }
  pauta:
    type: pauta
    align: any
    inputs:
      tie_points: tri.tie_points
      frame: { from: camera.frame, queue: 16 }
    params: { window: 0, num_ratios: 2000, seed: 1 }
  besl:
    type: besl
    inputs: { tie_points: pauta.tie_points, scale: pauta.scale }
    params: { thresholds_m: [0.2, 0.1, 0.05], ransac: true }
  report:
    type: report_writer
    inputs: { report: besl.report }
    params: { dir: reports }
