# plane_boundary: the plane boundaries of 5 synthetic room frames (320x240 depth,
# 640x480 colour) refined on colour line segments. No sink takes PlaneBoundaries: the
# metrics table at the end shows one boundary set per frame.
#   rgbdflow run nodes/plane_boundary/example.yaml --out /tmp/plane_boundary
graph: plane_boundary_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 5, width: 320, height: 240, color_width: 640, color_height: 480, seed: 7 }
  planes:
    type: planes
    inputs: { frame: camera.frame }
    params: { block_px: 8, min_inliers: 400 }
  boundary:
    type: plane_boundary
    inputs: { frame: camera.frame, planes: planes.planes }
    params: { min_region_px: 200 }
