# pauta: the SFM-to-depth scale of synthetic keyframe pairs.
#
#   rgbdflow run nodes/pauta/example.yaml --out out/
graph: pauta_example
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
  motion:
    type: five_point
    inputs: { matches: match.matches }
  tri:
    type: triangulation
    inputs: { inliers: motion.inliers, pose: motion.pose }
  pauta:
    type: pauta
    align: any
    inputs: { tie_points: tri.tie_points, frame: camera.frame }
