# Ground-truth trajectory of a TUM RGB-D directory (here the kitchen-50 excerpt) as a
# TUM file; the smallest end-to-end check of a data source and a sink.
#
#   camera --frame--> gt --pose--> traj  (=> <out>/kitchen50_gt.txt)
#
#   rgbdflow run examples/tum_trajectory.yaml --out /tmp/run
#   rgbdflow eval --gt ../shared/data/kitchen-50/groundtruth.txt --est /tmp/run/kitchen50_gt.txt
#
# The path is relative to the working directory (run from the repository root), or
# set RGBDFLOW_TEST_DATA to the folder holding kitchen-50. Intrinsics and the depth
# scale (1000) come from the dataset's camera.yaml.
graph: tum_trajectory
nodes:
  camera:
    type: tum_rgbd
    params: { path: "${RGBDFLOW_TEST_DATA:-../shared/data}/kitchen-50", on_error: skip }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: kitchen50_gt.txt }
