// Spectral sharpness (see sharpness.hpp).
#include "rgbdflow/quality/sharpness.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace rgbdflow::wta {
namespace {

cv::Mat to_grey_float(const cv::Mat& image, int max_side) {
  cv::Mat g;
  if (image.channels() == 3)
    cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  else
    g = image;
  if (max_side > 0 && std::max(g.cols, g.rows) > max_side) {
    const double s = static_cast<double>(max_side) / std::max(g.cols, g.rows);
    cv::resize(g, g, cv::Size(), s, s, cv::INTER_AREA);
  }
  cv::Mat f;
  g.convertTo(f, CV_32F);
  return f;
}

// Swaps quadrants so that the zero frequency is at the centre (fftshift).
void fftshift(cv::Mat& m) {
  const int cx = m.cols / 2, cy = m.rows / 2;
  cv::Mat out(m.size(), m.type());
  // Destination quadrant of each source quadrant, for odd sizes too.
  const int w0 = cx, w1 = m.cols - cx, h0 = cy, h1 = m.rows - cy;
  m(cv::Rect(0, 0, w1, h1)).copyTo(out(cv::Rect(w0, h0, w1, h1)));
  m(cv::Rect(w1, 0, w0, h1)).copyTo(out(cv::Rect(0, h0, w0, h1)));
  m(cv::Rect(0, h1, w1, h0)).copyTo(out(cv::Rect(w0, 0, w1, h0)));
  m(cv::Rect(w1, h1, w0, h0)).copyTo(out(cv::Rect(0, 0, w0, h0)));
  m = out;
}

cv::Mat log_spectrum(const cv::Mat& grey) {
  cv::Mat F;
  cv::dft(grey, F, cv::DFT_COMPLEX_OUTPUT);
  cv::Mat planes[2];
  cv::split(F, planes);
  cv::Mat mag;
  cv::magnitude(planes[0], planes[1], mag);
  mag += 1.0f;
  cv::log(mag, mag);
  fftshift(mag);
  double mx = 0;
  cv::minMaxLoc(mag, nullptr, &mx);
  if (mx > 0) mag *= 1.0 / mx;
  return mag;
}

}  // namespace

cv::Mat centred_log_spectrum(const cv::Mat& image) { return log_spectrum(to_grey_float(image, 0)); }

double spectral_sharpness(const cv::Mat& image, const SharpnessOptions& o) {
  CV_Assert(!image.empty());
  const cv::Mat s = log_spectrum(to_grey_float(image, o.max_side_px));
  const int above = cv::countNonZero(s > o.threshold);
  return static_cast<double>(above) / static_cast<double>(s.total());
}

}  // namespace rgbdflow::wta
