# Winner-take-all frame quality: spectral sharpness, plane flatness, the quality gate
# and the scorer that also builds the WTA plane map (rgbdflow_planes).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_algo(NAME quality
  SOURCES src/sharpness.cpp src/frame_quality.cpp src/wta_scorer.cpp
  DEPS rgbdflow::types rgbdflow_planes opencv_core
  PRIVATE_DEPS opencv_imgproc)
