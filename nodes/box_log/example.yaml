# box_log: one production-line cycle (6 empty, 4 in, 10 still, 4 out frames) measured by
# box_measure, logged as CSV and JSON (=> <out>/boxes.csv, <out>/boxes.json).
#   rgbdflow run nodes/box_log/example.yaml --out /tmp/run
graph: box_log_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: boxes, frames: 24, width: 320, height: 180, color_width: 480, color_height: 270,
              box_empty_frames: 6, box_move_frames: 4, box_still_frames: 10 }
  measure:
    type: box_measure
    inputs: { frame: camera.frame }
    params: { still_time_s: 0.2, min_object_px: 100 }
  log:
    type: box_log
    inputs: { measurement: measure.measurement }
    params: { csv: boxes.csv, json: boxes.json }
