// Frame sharpness of the winner-take-all method: the share of the pixels of the
// normalised, centred Fourier magnitude spectrum that lie above a threshold.
//   G = grey image (float), F = DFT(G), S = log(1 + |F|) with the zero frequency moved
//   to the centre (fftshift), S_n = S / max S (the zero-frequency term; the minimum of
//   S is log 1 = 0 in the limit, and using the measured minimum instead made blurred
//   images score higher: blur drives some frequencies to 0 and stretches the range),
//   sharpness = |{ (u, v) : S_n(u, v) > threshold }| / (W H).
// Blur attenuates the high frequencies, which are most of the spectrum's pixels, so
// fewer of them stay above the threshold. Plain OpenCV core + imgproc.
#pragma once

#include <opencv2/core.hpp>

namespace rgbdflow::wta {

struct SharpnessOptions {
  double threshold = 0.45;  ///< on the normalised log magnitude, (0, 1)
  int max_side_px = 0;      ///< > 0: shrink the image first so its longer side is at most this [px]
};

/// The normalised, centred log magnitude spectrum S_n (CV_32FC1, values in [0, 1]).
cv::Mat centred_log_spectrum(const cv::Mat& image);

/// Sharpness in [0, 1] of a BGR (CV_8UC3) or grey (CV_8UC1 / CV_32FC1) image.
double spectral_sharpness(const cv::Mat& image, const SharpnessOptions& options = {});

}  // namespace rgbdflow::wta
