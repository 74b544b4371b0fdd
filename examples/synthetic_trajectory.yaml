# Ground-truth trajectory of the synthetic corridor (26.5 m, 300 frames) as a TUM file.
#
#   camera --frame--> gt --pose--> traj  (=> <out>/corridor_gt.txt)
#
#   rgbdflow run examples/synthetic_trajectory.yaml --out /tmp/run
#
# The reference for an estimate of the corridor, e.g. the main job's (same seed and
# frames as examples/enhanced_rgbd_mapping.yaml; `rgbdflow run` of that graph first):
#   rgbdflow eval --gt /tmp/run/corridor_gt.txt --est out/trajectory.txt --plot /tmp/run/ate.png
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
