# Every example graph runs on a short sequence through the real plugins; the run's
# metrics must show bounded queues and, for the map, poses that were all paired.
rgbdflow_add_gtest(NAME integration_examples_test SOURCES examples_test.cpp TIMEOUT 900 LABELS integration)
target_compile_definitions(integration_examples_test PRIVATE RGBDFLOW_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
