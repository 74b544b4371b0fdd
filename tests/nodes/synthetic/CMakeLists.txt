# Synthetic RGB-D dataset: renderer / sensor-model algorithm tests and the node test.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc features2d)
rgbdflow_add_gtest(NAME synthetic_algo_test SOURCES synthetic_algo_test.cpp
  LIBS rgbdflow_synthetic opencv_features2d opencv_imgproc)
rgbdflow_add_gtest(NAME synthetic_node_test SOURCES synthetic_node_test.cpp
  LIBS rgbdflow::payloads rgbdflow_synthetic)
add_dependencies(synthetic_node_test rgbdflow_node_synthetic_rgbd)
