# Two-view plane-sweep stereo with known poses and the stereo keyframe policy: dense
# depth of the far field from colour.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_algo(NAME stereo SOURCES src/plane_sweep.cpp src/pair_refine.cpp
  DEPS rgbdflow::types Eigen3::Eigen opencv_core PRIVATE_DEPS opencv_imgproc rgbdflow_features rgbdflow_sfm)
target_compile_features(rgbdflow_stereo PUBLIC cxx_std_20)
