// Procedural, tileable texture tables for the synthetic renderer.
#include "texture.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace rgbdflow::synth {

namespace {

/// Tileable 2^k upsampling by bicubic interpolation of the wrapped image.
cv::Mat upsample_wrapped(const cv::Mat& m, int factor) {
  cv::Mat padded, up;
  cv::copyMakeBorder(m, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
  cv::resize(padded, up, cv::Size(padded.cols * factor, padded.rows * factor), 0, 0, cv::INTER_CUBIC);
  return up(cv::Rect(2 * factor, 2 * factor, m.cols * factor, m.rows * factor));
}

/// Tileable multi-octave value noise of size x size: random lattices from `coarsest`
/// cells per side, doubling `octaves` times, each added to the upsampled sum of the
/// coarser ones; weights[k] per octave. The result is upsampled to `size`.
cv::Mat fractal_noise(cv::RNG& rng, int size, int coarsest, int octaves, const float* weights, int channels) {
  cv::Mat acc(coarsest, coarsest, CV_32FC(channels));
  rng.fill(acc, cv::RNG::UNIFORM, -weights[0], weights[0]);
  for (int k = 1; k < octaves; ++k) {
    acc = upsample_wrapped(acc, 2);
    cv::Mat lattice(acc.size(), acc.type());
    rng.fill(lattice, cv::RNG::UNIFORM, -weights[k], weights[k]);
    acc += lattice;
  }
  return acc.cols < size ? upsample_wrapped(acc, size / acc.cols) : acc;
}

void normalise(cv::Mat& m, double mean, double stddev) {
  cv::Scalar mu, sd;
  cv::meanStdDev(m.reshape(1), mu, sd);
  m.convertTo(m, m.type(), stddev / std::max(sd[0], 1e-9), mean - mu[0] * stddev / std::max(sd[0], 1e-9));
}

/// Draws a shape at (x, y) and at its wrapped copies so that the table tiles.
template <class Draw>
void draw_wrapped(int size, double x, double y, double extent, Draw draw) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const double cx = x + dx * size;
      const double cy = y + dy * size;
      if (cx + extent < 0 || cx - extent >= size || cy + extent < 0 || cy - extent >= size) continue;
      draw(cx, cy);
    }
}

}  // namespace

TextureSet make_textures() {
  constexpr int N = 1 << TextureSet::kLog2Size;
  cv::RNG rng(0x5EEDull);
  TextureSet t;

  // Value noise, lattice cells of 256 down to 4 texels; the weights favour the mid
  // frequencies that SIFT's scale space sees at 1-4 m.
  const float weights[] = {0.9f, 0.8f, 0.8f, 0.7f, 0.6f, 0.5f, 0.35f};
  cv::Mat noise = fractal_noise(rng, N, N / 256, 7, weights, 1);
  normalise(noise, 128.0, 34.0);
  cv::Mat pattern;
  noise.convertTo(pattern, CV_8U);

  // High-contrast shapes: discs, rings, rotated rectangles and strokes with radii
  // log-uniform in [3, 48] texels, dark or light.
  const int shapes = 5200;
  for (int i = 0; i < shapes; ++i) {
    const double x = rng.uniform(0.0, static_cast<double>(N));
    const double y = rng.uniform(0.0, static_cast<double>(N));
    const double r = 3.0 * std::pow(16.0, rng.uniform(0.0, 1.0));
    const int v = rng.uniform(0.0, 1.0) < 0.5 ? rng.uniform(0, 70) : rng.uniform(185, 256);
    const cv::Scalar c(v);
    const int kind = rng.uniform(0, 10);
    const double angle = rng.uniform(0.0, CV_PI);
    const double aspect = rng.uniform(0.3, 1.0);
    const int thick = std::max(1, static_cast<int>(r * rng.uniform(0.15, 0.4)));
    draw_wrapped(N, x, y, r + thick, [&](double cx, double cy) {
      const cv::Point2d p(cx, cy);
      constexpr int kShift = 4;  // sub-texel positions
      auto fix = [](const cv::Point2d& q) { return cv::Point(cvRound(q.x * 16), cvRound(q.y * 16)); };
      if (kind < 4) {
        cv::circle(pattern, fix(p), cvRound(r * 16), c, cv::FILLED, cv::LINE_AA, kShift);
      } else if (kind < 5) {
        cv::circle(pattern, fix(p), cvRound(r * 16), c, thick, cv::LINE_AA, kShift);
      } else if (kind < 8) {
        const cv::Point2d a(std::cos(angle) * r, std::sin(angle) * r);
        const cv::Point2d b(-std::sin(angle) * r * aspect, std::cos(angle) * r * aspect);
        const cv::Point pts[4] = {fix(p + a + b), fix(p + a - b), fix(p - a - b), fix(p - a + b)};
        cv::fillConvexPoly(pattern, pts, 4, c, cv::LINE_AA, kShift);
      } else {
        const cv::Point2d a(std::cos(angle) * r, std::sin(angle) * r);
        cv::line(pattern, fix(p - a), fix(p + a), c, thick, cv::LINE_AA, kShift);
      }
    });
  }

  // Colour variation: smooth, three independent channels, cells of 512..128 texels.
  const float tint_weights[] = {1.0f, 0.5f, 0.33f};
  cv::Mat tint = fractal_noise(rng, N, N / 512, 3, tint_weights, 3);
  normalise(tint, 128.0, 44.0);
  cv::Mat tint8;
  tint.convertTo(tint8, CV_8UC3);  // saturates
  cv::Mat packed(N, N, CV_8UC4);
  const cv::Mat planes[] = {tint8, pattern};
  const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
  cv::mixChannels(planes, 2, &packed, 1, from_to, 4);

  // Mip levels: 2x2 box averages (exact for power-of-two sizes, still tileable).
  t.levels.push_back(packed);
  while (t.levels.back().cols > 4) {
    cv::Mat half;
    cv::resize(t.levels.back(), half, cv::Size(t.levels.back().cols / 2, t.levels.back().rows / 2), 0, 0,
               cv::INTER_AREA);
    t.levels.push_back(half);
  }
  return t;
}

std::shared_ptr<const TextureSet> shared_textures() {
  // Constant data, not state: built once (thread-safe), the same for every caller.
  static const std::shared_ptr<const TextureSet> table = std::make_shared<const TextureSet>(make_textures());
  return table;
}

}  // namespace rgbdflow::synth
