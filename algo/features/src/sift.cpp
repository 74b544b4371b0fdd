// SIFT through OpenCV: grey conversion + detectAndCompute, or the native-resolution
// DoG keypoints (dog.cpp) described by OpenCV's SIFT descriptor.
#include "rgbdflow/features/sift.hpp"

#include "rgbdflow/features/dog.hpp"

#include <stdexcept>
#include <string>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::colour {

void set_opencv_threads(int n) { cv::setNumThreads(n); }
int opencv_threads() { return cv::getNumThreads(); }

SiftDetector::SiftDetector(const SiftOptions& o)
    : o_(o),
      sift_(cv::SIFT::create(o.n_features, o.n_octave_layers, o.contrast_threshold, o.edge_threshold,
                             o.sigma)) {
  if (!(o.image_scale > 0.0 && o.image_scale <= 1.0))
    throw std::invalid_argument("SiftDetector: image_scale must be in (0, 1], got " +
                                std::to_string(o.image_scale));
  if (o.first_octave != -1 && o.first_octave != 0)
    throw std::invalid_argument("SiftDetector: first_octave must be -1 or 0, got " +
                                std::to_string(o.first_octave));
}

void SiftDetector::detect_and_describe(const cv::Mat& grey, SiftResult& r) const {
  if (o_.first_octave < 0) {
    sift_->detectAndCompute(grey, cv::noArray(), r.keypoints, r.descriptors);
    return;
  }
  DogOptions d;
  d.n_octave_layers = o_.n_octave_layers;
  d.contrast_threshold = o_.contrast_threshold;
  d.edge_threshold = o_.edge_threshold;
  d.sigma = o_.sigma;
  r.keypoints = detect_dog_keypoints(grey, d);
  if (o_.n_features > 0) cv::KeyPointsFilter::retainBest(r.keypoints, o_.n_features);
  // Every keypoint's octave is >= 0: OpenCV builds its pyramid from the native image.
  sift_->compute(grey, r.keypoints, r.descriptors);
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
  if (o_.image_scale != 1.0) {
    cv::Mat small;
    cv::resize(grey, small, cv::Size(), o_.image_scale, o_.image_scale, cv::INTER_AREA);
    detect_and_describe(small, r);
    const auto s = static_cast<float>(o_.image_scale);
    for (auto& k : r.keypoints) {  // back to full-resolution pixels (pixel centres at integers)
      k.pt = (k.pt + cv::Point2f(0.5f, 0.5f)) / s - cv::Point2f(0.5f, 0.5f);
      k.size /= s;
    }
  } else {
    detect_and_describe(grey, r);
  }
  if (r.keypoints.empty()) {
    r.status = "no keypoints (no texture?)";
    r.descriptors.create(0, 128, CV_32F);
  }
  return r;
}

}  // namespace rgbdflow::colour
