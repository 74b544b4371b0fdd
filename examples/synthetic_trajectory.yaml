# Ground-truth trajectory of the synthetic corridor (26.5 m, 300 frames) as a TUM file.
#
#   camera --frame--> gt --pose--> traj  (=> <out>/corridor_gt.txt)
#
#   rgbdflow run examples/synthetic_trajectory.yaml --out /tmp/run
#   rgbdflow eval --gt /tmp/run/corridor_gt.txt --est <your estimate> --plot /tmp/run/ate.png
graph: synthetic_trajectory
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, seed: 7 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: corridor_gt.txt }
