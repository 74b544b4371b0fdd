# Consumer half of the two-process split (see split_capture.yaml): takes the frames
# from DDS with their original sequence numbers and stamps, turns each frame's ground
# truth into a pose and writes a TUM trajectory. Ends on the publisher's end-of-stream
# marker (or after 30 s without a frame).
#
#   [DDS rgbdflow/split/frame] --> frames --frame--> truth --pose--> out (split_trajectory.txt)
graph: split_fusion
nodes:
  frames:
    type: dds_subscribe
    params: { topic: rgbdflow/split/frame, type: RgbdFrame, depth: 64, timeout_s: 30 }
  truth:
    type: gt_pose
    inputs: { frame: frames.frame }
  out:
    type: trajectory_writer
    inputs: { pose: truth.pose }
    params: { file: split_trajectory.txt }
