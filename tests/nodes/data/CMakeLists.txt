# Tests of the data area: rgbdflow_io formats, TUM reader, eval, calibrate,
# and (when the runtime is built) the data nodes through the harness and graphs.
rgbdflow_add_gtest(NAME data_eval_test SOURCES data_eval_test.cpp LIBS rgbdflow_eval rgbdflow_io)
