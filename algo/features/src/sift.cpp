// SIFT through OpenCV: grey conversion + detectAndCompute.
#include "rgbdflow/features/sift.hpp"

#include <stdexcept>
#include <string>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::colour {

void set_opencv_threads(int n) { cv::setNumThreads(n); }
int opencv_threads() { return cv::getNumThreads(); }

SiftDetector::SiftDetector(const SiftOptions& o)
    : scale_(o.image_scale),
      sift_(cv::SIFT::create(o.n_features, o.n_octave_layers, o.contrast_threshold, o.edge_threshold,
                             o.sigma)) {
  if (!(o.image_scale > 0.0 && o.image_scale <= 1.0))
    throw std::invalid_argument("SiftDetector: image_scale must be in (0, 1], got " +
                                std::to_string(o.image_scale));
}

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
  if (scale_ != 1.0) {
    cv::Mat small;
    cv::resize(grey, small, cv::Size(), scale_, scale_, cv::INTER_AREA);
    sift_->detectAndCompute(small, cv::noArray(), r.keypoints, r.descriptors);
    const auto s = static_cast<float>(scale_);
    for (auto& k : r.keypoints) {  // back to full-resolution pixels (pixel centres at integers)
      k.pt = (k.pt + cv::Point2f(0.5f, 0.5f)) / s - cv::Point2f(0.5f, 0.5f);
      k.size /= s;
    }
  } else {
    sift_->detectAndCompute(grey, cv::noArray(), r.keypoints, r.descriptors);
  }
  if (r.keypoints.empty()) {
    r.status = "no keypoints (no texture?)";
    r.descriptors.create(0, 128, CV_32F);
  }
  return r;
}

}  // namespace rgbdflow::colour
