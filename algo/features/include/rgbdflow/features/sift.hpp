// SIFT keypoints and descriptors of one image (OpenCV 4.6 features2d), the first
// step of the colour-motion stage (section 3.3 of the enhanced-mapping method).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace cv {
class SIFT;
}

namespace rgbdflow::colour {

struct SiftOptions {
  int n_features = 0;                ///< keep the best N keypoints; 0 = all
  int n_octave_layers = 3;           ///< layers per octave (Lowe: 3)
  double contrast_threshold = 0.04;  ///< DoG contrast threshold (OpenCV default 0.04)
  double edge_threshold = 10.0;      ///< principal-curvature ratio threshold
  double sigma = 1.6;                ///< Gaussian sigma of octave 0 [px]
  /// Detect on the image resized by this factor (area interpolation); keypoints are
  /// returned in full-resolution pixels (x_full = (x + 0.5) / scale - 0.5, size / scale).
  double image_scale = 1.0;
  /// The first octave of the scale space: -1 = OpenCV's detector on the image doubled
  /// (Lowe 2004 section 3.3: about 4x the keypoints, most of the cost); 0 = the
  /// native-resolution DoG detector of dog.hpp; both described by OpenCV's descriptor.
  int first_octave = -1;
};

struct SiftResult {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  ///< CV_32F, keypoints.size() x 128
  std::string status;   ///< "" or why there are no keypoints (empty image, no texture)
};

/// cv::setNumThreads(n): OpenCV's worker threads for the whole process (all its users).
void set_opencv_threads(int n);
/// cv::getNumThreads().
[[nodiscard]] int opencv_threads();

/// Holds one configured OpenCV SIFT instance (creation is not free; one per thread).
class SiftDetector {
 public:
  /// Throws std::invalid_argument when options.image_scale is not in (0, 1].
  explicit SiftDetector(const SiftOptions& options);
  ~SiftDetector();
  SiftDetector(const SiftDetector&) = delete;
  SiftDetector& operator=(const SiftDetector&) = delete;

  /// `image`: CV_8UC3 (BGR) or CV_8UC1. Throws std::invalid_argument on other types.
  [[nodiscard]] SiftResult detect(const cv::Mat& image) const;

 private:
  void detect_and_describe(const cv::Mat& grey, SiftResult& r) const;

  SiftOptions o_;
  cv::Ptr<cv::SIFT> sift_;
};

}  // namespace rgbdflow::colour
