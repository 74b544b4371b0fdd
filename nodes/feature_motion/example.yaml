# feature_motion: the metric motion of each frame of a short synthetic sweep against its
# colour keyframe from matched SIFT keypoints with depth, with its report.
#
#   rgbdflow run nodes/feature_motion/example.yaml --out out/
graph: feature_motion_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 30, path_frames: 30, seed: 7 }
  sift:
    type: sift
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs: { features: sift.features }
  features:
    type: feature_motion
    inputs: { matches: match.matches }
  report:
    type: report_writer
    inputs: { report: features.report }
