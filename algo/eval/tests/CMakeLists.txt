# rgbdflow_eval: ATE / RPE against hand-derived vectors and vectors/{gt,est}.txt, whose
# figures an independent pure-Python implementation (vectors/reference.py) computed.
rgbdflow_add_gtest(NAME eval_test SOURCES eval_test.cpp LIBS rgbdflow_eval rgbdflow_io)
target_compile_definitions(eval_test PRIVATE RGBDFLOW_DATA_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
