# sift on a few synthetic room frames.
#
#   rgbdflow run nodes/sift/example.yaml --out out/
graph: sift_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 9, width: 320, height: 240, color_width: 320, color_height: 240, seed: 7 }
  sift:
    type: sift
    inputs: { frame: camera.frame }
