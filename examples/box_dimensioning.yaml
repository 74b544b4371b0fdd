# Box dimensioning on a production line (synthetic): boxes of random known size slide
# onto a platform, are held still and leave; box_measure learns the empty platform,
# waits until each box is still for 0.5 s, measures length x width x height [mm]
# (depth, then edges refined in the 1920x1080 colour image) and box_log writes
# boxes.csv / boxes.json. box_mode mixed adds the bad inputs every dimensioner must
# flag: two boxes at once, a box across the image border, a non-box L-shape.
#
#   synthetic_rgbd (boxes) --frame--> box_measure --measurement--> box_log
#
#   rgbdflow run examples/box_dimensioning.yaml -o out/boxes
#
# Every measurement (valid or with its bad-input status) is also published on the
# DDS topic rgbdflow/boxes (type rgbdflow::msgs::BoxMeasurement, metres), reliable and
# transient local: a subscriber that starts while the line runs first gets the last 50
# measurements, then the live ones. In a second terminal (exits at the end of stream):
#   rgbdflow monitor --topic rgbdflow/boxes
graph: box_dimensioning
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: boxes, box_mode: mixed, frames: 360, camera_height_m: 0.3, seed: 1 }
  measure:
    type: box_measure
    inputs: { frame: camera.frame }
    params: { still_time_s: 0.5, height_threshold_m: 0.01, background_frames: 5 }
    publish: { measurement: { topic: rgbdflow/boxes, reliability: reliable, durability: transient_local, depth: 50 } }
  log:
    type: box_log
    inputs: { measurement: measure.measurement }
    params: { csv: boxes.csv, json: boxes.json }
