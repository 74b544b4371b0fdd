# plane_odometry: camera motion from matched planes (algorithm in rgbdflow_planes_algo).
# rgbdflow_planes_algo comes from nodes/planes (keep 'planes' in RGBDFLOW_NODES); the
# target is resolved at generate time, so folder order does not matter.
rgbdflow_add_node(NAME plane_odometry SOURCES plane_odometry_node.cpp LIBS rgbdflow::types rgbdflow_planes_algo)
