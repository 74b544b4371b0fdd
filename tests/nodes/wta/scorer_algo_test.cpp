// Spectral sharpness and the quality gate on synthetic room frames.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "planes/algo/plane_extraction.hpp"
#include "planes/algo/plane_fit.hpp"
#include "rgbdflow/synthetic/render.hpp"
#include "wta_scorer/algo/frame_quality.hpp"
#include "wta_scorer/algo/sharpness.hpp"

namespace rs = rgbdflow::synth;
namespace rw = rgbdflow::wta;
namespace rp = rgbdflow::planes;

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

TEST(QualityGate, DepthReferredErrorFlagsANoisyFrameThatKeptOnlyItsNearPlanes) {
  // Clean: a far wall (2.5 m, RMS 5.5 mm, all sensor noise) and a near table (1 m,
  // 1.5 mm). Depth noise x3: the wall's cells fail the plane test and only the table
  // survives, at 4.5 mm.
  const std::vector<rw::PlaneArea> clean = {{2.0, 0.0055, 2.5}, {0.2, 0.0015, 1.0}};
  const std::vector<rw::PlaneArea> noisy = {{0.2, 0.0045, 1.0}};
  rw::QualityGate referred, raw({.error_ref_depth_m = 0});
  const auto c = referred.evaluate(0.8, clean), n = referred.evaluate(0.8, noisy);
  EXPECT_GT(n.rms_m, 3 * c.rms_m);
  EXPECT_LT(n.score, 0.5 * c.score);
  EXPECT_LT(n.flatness_m, c.flatness_m);
  // The raw area-weighted RMS calls the noisy frame the more accurate one.
  const auto cr = raw.evaluate(0.8, clean), nr = raw.evaluate(0.8, noisy);
  EXPECT_LT(nr.rms_m, cr.rms_m);
  EXPECT_GT(nr.score, cr.score);
}

TEST(QualityGate, AFrameWithoutAnyPlaneHasZeroFlatnessAndIsGated) {
  rw::GateOptions o;
  o.min_flatness_ratio = 0.5;
  rw::QualityGate g(o);
  const std::vector<rw::PlaneArea> planes = {{2.0, 0.004, 2.0}, {0.5, 0.002, 1.2}};
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(g.evaluate(0.8, planes).gated);
  const auto none = g.evaluate(0.8, std::vector<rw::PlaneArea>{});
  EXPECT_EQ(none.flatness_m, 0.0);
  EXPECT_EQ(none.score, 0.0);
  EXPECT_TRUE(none.gated);
  EXPECT_NE(none.status.find("flatness"), std::string::npos);
  // Without a plane input at all, flatness plays no part.
  const auto no_input = g.evaluate(0.8, std::nullopt);
  EXPECT_FALSE(no_input.gated);
  EXPECT_DOUBLE_EQ(no_input.score, 0.8);
}

TEST(QualityGate, NoisyDepthLowersFrameFlatnessAndScoreOnRoomFrames) {
  rs::Sequence seq(rs::SequenceOptions{});
  const rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  const rgbdflow::PinholeCamera& c = so.depth_camera;
  for (double scale : {2.0, 3.0}) {
    rs::SensorOptions no = so;
    no.noise_c0_m *= scale;
    no.noise_c2 *= scale;
    rs::Renderer rc(so), rn(no);
    for (int i : {20, 100}) {
      auto extract = [&](rs::Renderer& r) {
        return rp::extract_planes(r.render(seq.scene_at(i), seq.T_world_camera(i), i).depth,
                                  {c.fx, c.fy, c.cx, c.cy}, {});
      };
      const rp::ExtractResult ec = extract(rc), en = extract(rn);
      auto quality = [](const rp::ExtractResult& e) {
        std::vector<rw::PlaneArea> a;
        for (const auto& p : e.planes) a.push_back({p.area_m2, p.rms_m, p.centroid.z()});
        return rw::QualityGate().evaluate(0.8, a);
      };
      // Per plane (what the WTA plane map compares): a large plane seen in both ranks
      // lower in the noisy frame.
      int compared = 0;
      for (const auto& pc : ec.planes) {
        if (pc.area_m2 < 0.3) continue;
        for (const auto& pn : en.planes)
          if (pc.normal.dot(pn.normal) > 0.996 && std::abs(pc.d - pn.d) < 0.05) {
            EXPECT_LT(rp::flatness(pn.area_m2, pn.rms_m), rp::flatness(pc.area_m2, pc.rms_m))
                << "noise x" << scale << ", frame " << i;
            ++compared;
            break;
          }
      }
      if (scale == 2.0) {
        EXPECT_GE(compared, 2) << "frame " << i;
      }
      const auto qc = quality(ec), qn = quality(en);
      // The depth error follows the noise (x2, x3); flatness and score drop accordingly.
      EXPECT_GT(qn.rms_m, 0.8 * scale * qc.rms_m) << "noise x" << scale << ", frame " << i;
      EXPECT_LT(qn.flatness_m, 0.6 * qc.flatness_m) << "noise x" << scale << ", frame " << i;
      EXPECT_LT(qn.score, 0.6 * qc.score) << "noise x" << scale << ", frame " << i;
    }
  }
}
