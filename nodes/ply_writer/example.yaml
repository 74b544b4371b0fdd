# ply_writer: the mesh of a TSDF of the synthetic room fused at its ground-truth poses,
# as binary PLY (=> <out>/room_mesh.ply).
#   rgbdflow run nodes/ply_writer/example.yaml --out /tmp/run
graph: ply_writer_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 30, width: 160, height: 120, color_width: 160, color_height: 120 }
  fuse:
    type: vdb_fusion
    inputs: { frame: camera.frame }
    params: { pose_source: ground_truth, voxel_m: 0.04, truncation_m: 0.16, vdb_file: "", mesh_file: "",
              preview_file: "" }
  mesh_out:
    type: ply_writer
    inputs: { mesh: fuse.mesh }
    params: { mesh_file: room_mesh.ply }
