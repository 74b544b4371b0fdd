# trajectory: absolute camera trajectory for every frame (eq. 11) + output point clouds.
rgbdflow_add_node(NAME trajectory SOURCES trajectory_node.cpp LIBS rgbdflow::payloads rgbdflow_trajectory)
rgbdflow_add_node_test(SOURCES trajectory_test.cpp)
