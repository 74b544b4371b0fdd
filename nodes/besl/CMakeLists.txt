# besl: rigid registration of scaled SFM points to depth points (eqs. 6-7), Table-2 report.
rgbdflow_add_node(NAME besl SOURCES besl_node.cpp LIBS rgbdflow::payloads rgbdflow_rigid)
rgbdflow_add_node_test(SOURCES besl_test.cpp LIBS rgbdflow_rigid_testing rgbdflow_scale)
