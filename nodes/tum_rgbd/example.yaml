# tum_rgbd: the first 30 frames of kitchen-50 (intrinsics and depth scale from its
# camera.yaml), their ground truth written as a TUM file (=> <out>/kitchen50_gt.txt).
# Run from the repository root, or set RGBDFLOW_TEST_DATA to the folder holding kitchen-50.
#   rgbdflow run nodes/tum_rgbd/example.yaml --out /tmp/run
graph: tum_rgbd_example
nodes:
  camera:
    type: tum_rgbd
    params: { path: "${RGBDFLOW_TEST_DATA:-../shared/data}/kitchen-50", max_frames: 30, on_error: skip }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: kitchen50_gt.txt }
