// DoG scale-space keypoints from the native resolution (Lowe 2004, sections 3-5).
#include "rgbdflow/features/dog.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::colour {
namespace {

constexpr int kBorder = 5;       ///< no extrema this close to an octave's edge [px]
constexpr int kMaxFitSteps = 5;  ///< sub-pixel fit iterations (Lowe section 4)
constexpr int kOrientationBins = 36;
constexpr double kOrientationSigma = 1.5;  ///< orientation window sigma / keypoint scale
constexpr double kOrientationRadius = 3.0 * kOrientationSigma;
constexpr double kOrientationPeak = 0.8;  ///< further orientations above this share of the peak

/// One octave: S + 3 Gaussian scales and their S + 2 differences (CV_32F, values 0..255).
struct Octave {
  std::vector<cv::Mat> gauss, dog;
};

std::vector<Octave> build_pyramid(const cv::Mat& grey, const DogOptions& o) {
  const int S = o.n_octave_layers;
  const int n_octaves = std::max(
      1, static_cast<int>(std::lround(std::log2(static_cast<double>(std::min(grey.cols, grey.rows))) - 2)));
  // sigma of scale i (octave units): sigma k^i, k = 2^(1/S); each scale blurs the previous
  // by sqrt((sigma k^i)^2 - (sigma k^(i-1))^2) (Lowe section 3).
  std::vector<double> step(S + 3);
  const double k = std::pow(2.0, 1.0 / S);
  for (int i = 1; i < S + 3; ++i) {
    const double prev = o.sigma * std::pow(k, i - 1), total = prev * k;
    step[i] = std::sqrt(total * total - prev * prev);
  }
  std::vector<Octave> pyr(n_octaves);
  cv::Mat base;
  grey.convertTo(base, CV_32F);
  const double first = std::sqrt(std::max(o.sigma * o.sigma - o.camera_sigma * o.camera_sigma, 0.01));
  cv::GaussianBlur(base, base, cv::Size(), first, first);
  for (int oct = 0; oct < n_octaves; ++oct) {
    auto& g = pyr[oct].gauss;
    g.resize(S + 3);
    if (oct == 0) {
      g[0] = base;
    } else {  // scale S of the previous octave has twice the first sigma: every second pixel
      const cv::Mat& src = pyr[oct - 1].gauss[S];
      cv::resize(src, g[0], cv::Size(src.cols / 2, src.rows / 2), 0, 0, cv::INTER_NEAREST);
    }
    for (int i = 1; i < S + 3; ++i) cv::GaussianBlur(g[i - 1], g[i], cv::Size(), step[i], step[i]);
    auto& d = pyr[oct].dog;
    d.resize(S + 2);
    for (int i = 0; i < S + 2; ++i) cv::subtract(g[i + 1], g[i], d[i]);
  }
  return pyr;
}

/// v = D(layer, r, c) is >= (v > 0) or <= (v < 0) all 26 neighbours in space and scale;
/// the own layer first (most samples fail there).
bool is_extremum(const Octave& oc, int layer, int r, int c, float v) {
  const auto beats = [v](const float* row, int c0) {
    return v > 0 ? (row[c0 - 1] <= v && row[c0] <= v && row[c0 + 1] <= v)
                 : (row[c0 - 1] >= v && row[c0] >= v && row[c0 + 1] >= v);
  };
  const cv::Mat& m = oc.dog[layer];
  if (!beats(m.ptr<float>(r - 1), c) || !beats(m.ptr<float>(r + 1), c)) return false;
  const float* row = m.ptr<float>(r);
  if (v > 0 ? (row[c - 1] > v || row[c + 1] > v) : (row[c - 1] < v || row[c + 1] < v)) return false;
  for (const int l : {layer - 1, layer + 1}) {
    const cv::Mat& n = oc.dog[l];
    for (int y = r - 1; y <= r + 1; ++y)
      if (!beats(n.ptr<float>(y), c)) return false;
  }
  return true;
}

struct Fit {
  int layer, r, c;
  float xc, xr, xs;  ///< offsets of the quadratic's extremum [px, px, scales]
  float contrast;    ///< D(x^) on the [0, 1] image
  float dxx, dyy, dxy;
};

/// The 3-D quadratic fit of D around a sample (Lowe eq. 2-3), moved to the neighbour
/// while an offset exceeds half a sample; false when it leaves the octave or does not settle.
bool fit_extremum(const Octave& oc, int S, int layer, int r, int c, Fit& f) {
  constexpr float kImage = 1.f / 255.f;  // D on the [0, 1] image
  constexpr float kFirst = kImage * 0.5f, kSecond = kImage, kCross = kImage * 0.25f;
  const int rows = oc.dog[0].rows, cols = oc.dog[0].cols;
  cv::Vec3f grad;
  cv::Vec3f x;
  int step = 0;
  for (; step < kMaxFitSteps; ++step) {
    const cv::Mat &img = oc.dog[layer], &prv = oc.dog[layer - 1], &nxt = oc.dog[layer + 1];
    auto at = [](const cv::Mat& m, int y, int xx) { return m.at<float>(y, xx); };
    grad =
        cv::Vec3f((at(img, r, c + 1) - at(img, r, c - 1)) * kFirst,
                  (at(img, r + 1, c) - at(img, r - 1, c)) * kFirst, (at(nxt, r, c) - at(prv, r, c)) * kFirst);
    const float v2 = at(img, r, c) * 2.f;
    f.dxx = (at(img, r, c + 1) + at(img, r, c - 1) - v2) * kSecond;
    f.dyy = (at(img, r + 1, c) + at(img, r - 1, c) - v2) * kSecond;
    const float dss = (at(nxt, r, c) + at(prv, r, c) - v2) * kSecond;
    f.dxy = (at(img, r + 1, c + 1) - at(img, r + 1, c - 1) - at(img, r - 1, c + 1) + at(img, r - 1, c - 1)) *
            kCross;
    const float dxs =
        (at(nxt, r, c + 1) - at(nxt, r, c - 1) - at(prv, r, c + 1) + at(prv, r, c - 1)) * kCross;
    const float dys =
        (at(nxt, r + 1, c) - at(nxt, r - 1, c) - at(prv, r + 1, c) + at(prv, r - 1, c)) * kCross;
    const cv::Matx33f H(f.dxx, f.dxy, dxs, f.dxy, f.dyy, dys, dxs, dys, dss);
    x = -(H.solve(grad, cv::DECOMP_LU));  // Eq. (3): x^ = -H^-1 dD/dx
    if (std::abs(x[0]) < 0.5f && std::abs(x[1]) < 0.5f && std::abs(x[2]) < 0.5f) break;
    constexpr float kFar = static_cast<float>(std::numeric_limits<int>::max() / 3);
    if (!(std::abs(x[0]) < kFar && std::abs(x[1]) < kFar && std::abs(x[2]) < kFar)) return false;
    c += static_cast<int>(std::lround(x[0]));
    r += static_cast<int>(std::lround(x[1]));
    layer += static_cast<int>(std::lround(x[2]));
    if (layer < 1 || layer > S || c < kBorder || c >= cols - kBorder || r < kBorder || r >= rows - kBorder)
      return false;
  }
  if (step >= kMaxFitSteps) return false;
  f.layer = layer;
  f.r = r;
  f.c = c;
  f.xc = x[0];
  f.xr = x[1];
  f.xs = x[2];
  f.contrast = oc.dog[layer].at<float>(r, c) * kImage + 0.5f * grad.dot(x);  // Eq. (3): D(x^)
  return true;
}

/// Gradient-orientation histogram around (c, r) of a Gaussian scale (Lowe section 5):
/// 36 bins over 360 degrees, each sample weighted by its magnitude and a Gaussian of
/// 1.5 x the keypoint scale, smoothed; returns the maximum.
float orientation_histogram(const cv::Mat& img, int r, int c, int radius, float sigma,
                            std::array<float, kOrientationBins>& hist) {
  std::array<float, kOrientationBins + 4> raw{};  // two guard bins either side
  // exp(-(i^2 + j^2) / (2 sigma^2)) = w[i] w[j]
  std::vector<float> w(2 * radius + 1);
  for (int i = -radius; i <= radius; ++i)
    w[i + radius] = std::exp(-static_cast<float>(i * i) / (2.f * sigma * sigma));
  for (int i = -radius; i <= radius; ++i) {
    const int y = r + i;
    if (y <= 0 || y >= img.rows - 1) continue;
    const float* up = img.ptr<float>(y - 1);
    const float* row = img.ptr<float>(y);
    const float* down = img.ptr<float>(y + 1);
    for (int j = -radius; j <= radius; ++j) {
      const int x = c + j;
      if (x <= 0 || x >= img.cols - 1) continue;
      const float dx = row[x + 1] - row[x - 1];
      const float dy = up[x] - down[x];                                       // y up
      int bin = cvRound(cv::fastAtan2(dy, dx) * (kOrientationBins / 360.f));  // [0, 360) degrees
      if (bin >= kOrientationBins) bin -= kOrientationBins;
      raw[bin + 2] += w[i + radius] * w[j + radius] * std::sqrt(dx * dx + dy * dy);
    }
  }
  constexpr int n = kOrientationBins;
  raw[1] = raw[n + 1];
  raw[0] = raw[n];
  raw[n + 2] = raw[2];
  raw[n + 3] = raw[3];
  float best = 0;
  for (int i = 0; i < n; ++i) {  // [1 4 6 4 1] / 16
    hist[i] = (raw[i] + raw[i + 4]) * (1.f / 16.f) + (raw[i + 1] + raw[i + 3]) * (4.f / 16.f) +
              raw[i + 2] * (6.f / 16.f);
    best = std::max(best, hist[i]);
  }
  return best;
}

}  // namespace

std::vector<cv::KeyPoint> detect_dog_keypoints(const cv::Mat& grey, const DogOptions& o) {
  if (grey.type() != CV_8UC1) throw std::invalid_argument("detect_dog_keypoints: expected CV_8UC1");
  std::vector<cv::KeyPoint> out;
  if (grey.cols < 2 * kBorder + 3 || grey.rows < 2 * kBorder + 3) return out;
  const int S = o.n_octave_layers;
  const std::vector<Octave> pyr = build_pyramid(grey, o);
  // Half the final contrast threshold, on the 0..255 samples, before the fit.
  const float pre = static_cast<float>(0.5 * o.contrast_threshold / S * 255.0);
  const double edge = o.edge_threshold;
  for (int oct = 0; oct < static_cast<int>(pyr.size()); ++oct) {
    const Octave& oc = pyr[oct];
    const int rows = oc.dog[0].rows, cols = oc.dog[0].cols;
    const float unit = static_cast<float>(1 << oct);
    for (int layer = 1; layer <= S; ++layer) {
      for (int r = kBorder; r < rows - kBorder; ++r) {
        const float* row = oc.dog[layer].ptr<float>(r);
        for (int c = kBorder; c < cols - kBorder; ++c) {
          const float v = row[c];
          if (std::abs(v) <= pre || !is_extremum(oc, layer, r, c, v)) continue;
          Fit f{};
          if (!fit_extremum(oc, S, layer, r, c, f)) continue;
          if (std::abs(f.contrast) * S < o.contrast_threshold) continue;
          // Eq. (4): Tr(H)^2 / Det(H) < (r + 1)^2 / r, principal curvatures of one sign.
          const double tr = f.dxx + f.dyy,
                       det = static_cast<double>(f.dxx) * f.dyy - static_cast<double>(f.dxy) * f.dxy;
          if (det <= 0 || tr * tr * edge >= (edge + 1) * (edge + 1) * det) continue;
          cv::KeyPoint kp;
          kp.pt =
              cv::Point2f((static_cast<float>(f.c) + f.xc) * unit, (static_cast<float>(f.r) + f.xr) * unit);
          kp.octave = oct + (f.layer << 8) + (static_cast<int>(std::lround((f.xs + 0.5) * 255)) << 16);
          const float scale_octave = static_cast<float>(o.sigma * std::pow(2.0, (f.layer + f.xs) / S));
          kp.size = scale_octave * unit * 2.f;
          kp.response = std::abs(f.contrast);
          std::array<float, kOrientationBins> hist{};
          const float best = orientation_histogram(
              oc.gauss[f.layer], f.r, f.c, static_cast<int>(std::lround(kOrientationRadius * scale_octave)),
              static_cast<float>(kOrientationSigma) * scale_octave, hist);
          const float floor_value = best * static_cast<float>(kOrientationPeak);
          constexpr int n = kOrientationBins;
          for (int j = 0; j < n; ++j) {
            const float left = hist[(j + n - 1) % n], right = hist[(j + 1) % n];
            if (!(hist[j] > left && hist[j] > right && hist[j] >= floor_value)) continue;
            // Parabola through the peak and its neighbours.
            float bin = static_cast<float>(j) + 0.5f * (left - right) / (left - 2 * hist[j] + right);
            bin = bin < 0 ? bin + n : (bin >= n ? bin - n : bin);
            kp.angle = 360.f - (360.f / n) * bin;
            if (std::abs(kp.angle - 360.f) < std::numeric_limits<float>::epsilon()) kp.angle = 0.f;
            out.push_back(kp);
          }
        }
      }
    }
  }
  cv::KeyPointsFilter::removeDuplicatedSorted(out);
  return out;
}

}  // namespace rgbdflow::colour
