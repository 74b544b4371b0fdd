# ate: prints (and writes) the ATE of estimated trajectories against a reference at the
# end of a run; no reference poses = a note, not a failure. rgbdflow_eval (tools/eval)
# is defined after nodes/: the name resolves at generation time.
rgbdflow_add_node(NAME ate SOURCES ate_node.cpp LIBS rgbdflow::payloads rgbdflow_eval)
