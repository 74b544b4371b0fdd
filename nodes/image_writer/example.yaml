# image_writer: the colour and depth (16-bit, 1 mm units) of the synthetic room as PNG
# files (=> <out>/room/color_000000.png, <out>/room/depth_000000.png, ...).
#   rgbdflow run nodes/image_writer/example.yaml --out /tmp/run
graph: image_writer_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 10, width: 320, height: 240, color_width: 320, color_height: 240 }
  png:
    type: image_writer
    inputs: { frame: camera.frame }
    params: { pattern: "room/{name}_%06d.png", depth_scale: 1000 }
