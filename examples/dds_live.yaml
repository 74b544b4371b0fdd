# Publishing on: a synthetic RGB-D sequence whose frames (JPEG colour + PNG depth),
# ground-truth poses and telemetry are published over DDS while the graph runs.
#
#   rgbdflow run examples/dds_live.yaml --out out/       # terminal 1
#   rgbdflow monitor                                     # terminal 2: live table
#   rgbdflow monitor --topic rgbdflow/live/pose          # terminal 3: echo the poses
#
#   camera ──frame──► gt ──pose──► writer (groundtruth.txt)
#     │                │
#     └► DDS rgbdflow/live/frame   └► DDS rgbdflow/live/pose
#
# Any DDS application with schemas/msgs/*.idl can subscribe (types
# rgbdflow::msgs::RgbdImage and rgbdflow::msgs::Pose; see plugins/dds/README.md).
graph: dds_live
extensions:
  dds: { transport: loopback, telemetry: on }
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }
    publish:
      frame: { topic: rgbdflow/live/frame, encoding: jpeg, reliability: best_effort, depth: 2 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
    publish:
      pose: rgbdflow/live/pose
  writer:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: groundtruth.txt }
