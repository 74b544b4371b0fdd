# keyframe_gate on a few synthetic room frames: which frames sift detects on.
#
#   rgbdflow run nodes/keyframe_gate/example.yaml --out out/
graph: keyframe_gate_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 9, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
  gate:
    type: keyframe_gate
    inputs: { frame: camera.frame }
    params: { min_tracked_share: 0.9 }
  sift:
    type: sift
    inputs: { frame: camera.frame, gate: gate.decision }
  match:
    type: matcher
    inputs: { features: sift.features }
    params: { keyframe_max_gap: 1 }
