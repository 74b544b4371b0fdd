// Difference-of-Gaussian keypoint detection starting at the image's native resolution
// (Lowe 2004, sections 3-5, with the first octave at the input size instead of a
// doubled image): scale-space extrema of the DoG, their sub-pixel / sub-scale fit, the
// contrast and edge tests, and the dominant gradient orientations. The keypoints are
// in OpenCV's cv::KeyPoint convention (octave word, size, angle) so that
// cv::SIFT::compute describes them on the native-resolution pyramid.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace rgbdflow::colour {

struct DogOptions {
  int n_octave_layers = 3;           ///< S: scales per octave (Lowe: 3)
  double contrast_threshold = 0.04;  ///< |D(x^)| * S below this is rejected (D on a [0, 1] image)
  double edge_threshold = 10.0;      ///< r: principal-curvature ratio limit (Lowe eq. 4)
  double sigma = 1.6;                ///< blur of each octave's first scale [px of that octave]
  double camera_sigma = 0.5;         ///< blur assumed in the input image [px]
};

/// Keypoints of `grey` (CV_8UC1) over octaves 0 .. round(log2(min(w, h))) - 3; pt in
/// input pixels, size = 2 sigma 2^(o + (layer + s^) / S), angle in degrees in OpenCV's
/// convention (360 - the gradient direction with y up), octave = o | layer << 8 |
/// round((s^ + 0.5) 255) << 16, response = |D(x^)|. Sorted and without duplicates
/// (cv::KeyPointsFilter::removeDuplicatedSorted). Throws std::invalid_argument on
/// another image type.
[[nodiscard]] std::vector<cv::KeyPoint> detect_dog_keypoints(const cv::Mat& grey, const DogOptions& options);

}  // namespace rgbdflow::colour
