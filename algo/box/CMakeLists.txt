# Box dimensioning on a static platform: depth segmentation, top plane and footprint
# fit, colour edge refinement, the production-line state machine.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
rgbdflow_add_algo(NAME box SOURCES src/box_measure.cpp DEPS rgbdflow::types opencv_core PRIVATE_DEPS opencv_imgproc)
