# box_measure: two production-line cycles (a single box, then a pair: the bad input
# `multiple_objects`), 320x180 depth and 480x270 colour; each event goes to
# <out>/boxes.csv and <out>/boxes.json.
#   rgbdflow run nodes/box_measure/example.yaml --out /tmp/box_measure
graph: box_measure_example
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: boxes, box_mode: mixed, frames: 48, width: 320, height: 180, color_width: 480,
              color_height: 270, box_empty_frames: 6, box_move_frames: 4, box_still_frames: 10 }
  measure:
    type: box_measure
    inputs: { frame: camera.frame }
    params: { still_time_s: 0.2, min_object_px: 100 }
  log:
    type: box_log
    inputs: { measurement: measure.measurement }
    params: { csv: boxes.csv, json: boxes.json }
