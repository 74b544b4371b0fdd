// Spectral sharpness and the quality gate on synthetic room frames.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic_render.hpp"
#include "wta_scorer/algo/frame_quality.hpp"
#include "wta_scorer/algo/sharpness.hpp"

namespace rs = rgbdflow::synth;
namespace rw = rgbdflow::wta;

namespace {

std::vector<cv::Mat> room_frames() {
  static std::vector<cv::Mat> frames = [] {
    rs::Sequence seq(rs::SequenceOptions{});
    rs::Renderer r(rs::default_sensor(rs::SceneKind::kRoom));
    std::vector<cv::Mat> f;
    for (int i : {0, 80, 160, 239}) f.push_back(r.render(seq.scene_at(i), seq.T_world_camera(i), i).color);
    return f;
  }();
  return frames;
}

// Motion blur of length L px along a direction: the image integrated over a
// displacement of L px (L + 1 taps, half-weight ends); 0 / 90 deg as separable 1-D
// kernels, other directions as a rotated 2-D kernel.
cv::Mat motion_blur(const cv::Mat& img, int L, double angle_deg) {
  cv::Mat k1 = cv::Mat::zeros(1, L + 1, CV_32F);
  for (int j = 0; j <= L; ++j) k1.at<float>(j) = (j == 0 || j == L) ? 0.5f : 1.0f;
  k1 /= cv::sum(k1)[0];
  cv::Mat kernel;
  if (angle_deg == 0.0) {
    kernel = k1;
  } else if (angle_deg == 90.0) {
    kernel = k1.t();
  } else {
    const int n = 2 * L + 1;
    cv::Mat k = cv::Mat::zeros(n, n, CV_32F);
    k1.copyTo(k(cv::Rect(L - L / 2, L, L + 1, 1)));
    const cv::Mat rot =
        cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(L), static_cast<float>(L)), angle_deg, 1.0);
    cv::warpAffine(k, kernel, rot, k.size(), cv::INTER_LINEAR);
    kernel /= cv::sum(kernel)[0];
  }
  cv::Mat out;
  cv::filter2D(img, out, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return out;
}

}  // namespace

TEST(Sharpness, MotionBlurredCopyRanksBelowOriginalForEveryLength) {
  const auto frames = room_frames();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const cv::Mat& img = frames[f];
    const double s0 = rw::spectral_sharpness(img);
    EXPECT_GT(s0, 0.3);
    for (int L = 1; L <= 15; ++L)
      for (double angle : {0.0, 90.0, 35.0}) {
        if (angle == 35.0 && f > 0) continue;  // one frame with an oblique kernel keeps the test fast
        const double s = rw::spectral_sharpness(motion_blur(img, L, angle));
        EXPECT_LT(s, s0) << "motion blur " << L << " px at " << angle << " deg";
      }
  }
}

TEST(Sharpness, GaussianBlurredCopyRanksBelowOriginalAndLongerBlurBelowShorter) {
  for (const cv::Mat& img : room_frames()) {
    const double s0 = rw::spectral_sharpness(img);
    double prev = s0;
    for (int L = 1; L <= 15; ++L) {
      // Blur length L px as a Gaussian with sigma = L / 2 (kernel 2 L + 1 taps).
      cv::Mat b;
      cv::GaussianBlur(img, b, cv::Size(2 * L + 1, 2 * L + 1), 0.5 * L);
      const double s = rw::spectral_sharpness(b);
      EXPECT_LT(s, s0) << "Gaussian blur " << L << " px";
      EXPECT_LT(s, prev) << "Gaussian blur " << L << " px vs " << L - 1;
      prev = s;
    }
  }
}

TEST(Sharpness, SpectrumIsCentredAndNormalised) {
  const cv::Mat s = rw::centred_log_spectrum(room_frames()[0]);
  double mn, mx;
  cv::Point pmax;
  cv::minMaxLoc(s, &mn, &mx, nullptr, &pmax);
  EXPECT_NEAR(mx, 1.0, 1e-6);
  EXPECT_GE(mn, 0.0);
  EXPECT_EQ(pmax, cv::Point(s.cols / 2, s.rows / 2));  // the zero frequency, moved to the centre
}

TEST(QualityGate, GatesRelativeToTheRunningMedianAndScoresNoisyPlanesLower) {
  rw::GateOptions o;
  o.min_sharpness_ratio = 0.8;
  rw::QualityGate g(o);
  EXPECT_FALSE(g.evaluate(0.8, std::nullopt).gated);
  EXPECT_FALSE(g.evaluate(0.79, std::nullopt).gated);
  const auto blurred = g.evaluate(0.5, std::nullopt);
  EXPECT_TRUE(blurred.gated);
  EXPECT_NE(blurred.status.find("sharpness"), std::string::npos);
  const auto clean = g.evaluate(0.8, std::vector<rw::PlaneArea>{{2.0, 0.002}, {1.0, 0.003}});
  const auto noisy = g.evaluate(0.8, std::vector<rw::PlaneArea>{{2.0, 0.01}, {1.0, 0.012}});
  EXPECT_FALSE(clean.gated);
  EXPECT_GT(clean.flatness_m, noisy.flatness_m);
  EXPECT_GT(clean.score, noisy.score);
}
