# Depth-only tracking of a TUM-layout folder (icp node: reference model | keyframe | frame)
# and its ATE against groundtruth.txt, printed at the end:
#
#   RGBDFLOW_TUM=../shared/data/kitchen-300 rgbdflow run examples/depth_tracking_tum.yaml --out out \
#       --set icp.reference=model
graph: ££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££££depth_tracking_tum
nodes:
  camera:
    type: tum_rgbd
    params: { path: "${RGBDFLOW_TUM:-../shared/data/kitchen-50}", depth_max_m: 3.0 }
  icp:
    type: icp
    inputs: { frame: camera.frame }
    params: { reference: keyframe, anchh.txt }
  ate:
    type: ate
    align: any
    inputs: { reference: gt.pose, pose: icp.pose }
    params: { file: "" }
