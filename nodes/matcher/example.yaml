# matcher: SIFT features of a few synthetic frames matched against keyframes.
#
#   rgbdflow run nodes/matcher/example.yaml --out out/
graph: matcher_example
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
