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
# Late subscribers: the graph does not wait for anyone (no wait_for_subscribers).
# The low-rate topics are transient local, so a subscriber that starts while the
# graph runs and asks for transient-local durability (`rgbdflow monitor` does) still
# gets everything: the poses keep a history of 1000 (every pose of the 300-frame
# corridor), the telemetry its last 4 samples. The frames are a live,
# best-effort stream: a subscriber sees the frames published after it matched. The
# monitors exit at the end of stream (`--stay` keeps them running).
#
# Any DDS application with schemas/msgs/*.idl can subscribe (types
# rgbdflow::msgs::RgbdImage and rgbdflow::msgs::Pose; see plugins/dds/README.md);
# with `naming: ros2` under extensions.dds the topics follow the ROS 2 mapping
# (rt/rgbdflow/live/pose, rgbdflow_msgs::msg::dds_::Pose_).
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
      pose: { topic: rgbdflow/live/pose, reliability: reliable, durability: transient_local, depth: 1000 }
  writer:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: groundtruth.txt }
