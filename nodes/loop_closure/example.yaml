# loop_closure: loop closures between the matcher's keyframes of a short synthetic sweep
# (keyframes at least 12 frames apart are compared), with its report.
#
#   rgbdflow run nodes/loop_closure/example.yaml --out out/
graph: loop_closure_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 40, path_frames: 40, seed: 7 }
  sift:
    type: sift
    inputs: { frame: camera.frame }
  match:
    type: matcher
    inputs: { features: sift.features }
    params: { keyframe_max_gap: 4 }
  loops:
    type: loop_closure
    inputs: { matches: match.matches }
    params: { min_gap_frames: 12 }
  report:
    type: report_writer
    inputs: { report: loops.report }
