// A 640x480 BGR test image of blurred uniform noise: texture everywhere, for detectors
// and trackers (features_test, keyframe_gate_test).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::colour::test {

inline cv::Mat textured_image(unsigned seed) {
  cv::Mat noise(480, 640, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat img;
  cv::GaussianBlur(noise, img, cv::Size(0, 0), 2.0);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

}  // namespace rgbdflow::colour::test
