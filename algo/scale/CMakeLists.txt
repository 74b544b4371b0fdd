# rgbdflow_scale: global scale between SFM points and metric depth points from random
# point-pair distance ratios and the iterative Pauta (3-sigma) rule, eqs. 3-5 of the
# enhanced-mapping method, and the window of keyframe pairs it is estimated over.
rgbdflow_add_algo(NAME scale SOURCES src/pauta.cpp src/scale_window.cpp DEPS rgbdflow::types Eigen3::Eigen)
