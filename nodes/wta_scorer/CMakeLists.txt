# wta_scorer: winner-take-all frame quality, gating and the WTA plane map (algorithm:
# algo/quality).
rgbdflow_add_node(NAME wta_scorer SOURCES wta_scorer_node.cpp LIBS rgbdflow::payloads rgbdflow_quality)
rgbdflow_add_node_test(SOURCES wta_scorer_test.cpp LIBS rgbdflow_planes rgbdflow_synthetic opencv_imgproc)
