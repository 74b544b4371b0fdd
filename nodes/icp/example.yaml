# icp: depth tracking of the first 20 frames of the synthetic room (frame-to-keyframe),
# anchored at the first frame's ground truth; the trajectory goes to <out>/trajectory.txt.
#
#   rgbdflow run nodes/icp/example.yaml --out /tmp/icp
graph: icp_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 20, path_frames: 0, depth_max_m: 3.0, seed: 7 }
  icp:
    type: icp
    inputs: { frame: camera.frame }
    params: { reference: keyframe, anchor: ground_truth }
  out:
    type: trajectory_writer
    inputs: { pose: icp.pose }
    params: { file: trajectory.txt }
