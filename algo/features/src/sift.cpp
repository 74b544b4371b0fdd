// SIFT through OpenCV: grey conversion + detectAndCompute.
#include "rgbdflow/features/sift.hpp"

#include <stdexcept>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::colour {

void set_opencv_threads(int n) { cv::setNumThreads(n); }
int opencv_threads() { return cv::getNumThreads(); }

SiftDetector::SiftDetector(const SiftOptions& o)
    : sift_(cv::SIFT::create(o.n_features, o.n_octave_layers, o.contrast_threshold, o.edge_threshold,
                             o.sigma)) {}

SiftDetector::~SiftDetector() = default;

SiftResult SiftDetector::detect(const cv::Mat& image) const {
  SiftResult r;
  if (image.empty()) {
    r.status = "empty image";
    r.descriptors.create(0, 128, CV_32F);
    return r;
  }
  cv::Mat grey;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC1) {
    grey = image;
  } else {
    throw std::invalid_argument("SiftDetector::detect: expected CV_8UC3 or CV_8UC1");
  }
  sift_->detectAndCompute(grey, cv::noArray(), r.keypoints, r.descriptors);
  if (r.keypoints.empty()) {
    r.status = "no keypoints (no texture?)";
    r.descriptors.create(0, 128, CV_32F);
  }
  return r;
}

}  // namespace rgbdflow::colour
