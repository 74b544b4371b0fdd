# Capture half of a pipeline that spans two processes (or machines) over DDS:
# renders synthetic RGB-D frames and publishes them; split_fusion.yaml consumes them.
#
#   rgbdflow run examples/split_fusion.yaml    # terminal 1 (waits for frames)
#   rgbdflow run examples/split_capture.yaml   # terminal 2 (waits for the subscriber)
#   rgbdflow monitor                           # terminal 3: both graphs live
#
#   camera --frame--> [DDS rgbdflow/split/frame] --> (split_fusion.yaml)
#
# The domain is $RGBDFLOW_DDS_DOMAIN (or 0); the transport is loopback (UDPv4 on
# 127.0.0.1 + shared memory). Lossless hand-over: the writer waits (at load time) for
# one subscriber, queues up to 64 frames and keeps all unacknowledged samples.
graph: split_capture
extensions:
  dds: { wait_for_subscribers: 1, wait_timeout_s: 30, queue: 64, history: keep_all, depth: 64 }
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: room, frames: 40, width: 320, height: 240, color_width: 320, color_height: 240 }
    publish:
      frame: { topic: rgbdflow/split/frame, reliability: reliable }
