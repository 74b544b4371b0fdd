// Algorithm tier of the keyframe gate: the predicted overlap of a fronto-parallel plane
// under known motions, and the gate's decisions (first frame, overlap, gap, unknown motion).
#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "textured_image.hpp"
#include "rgbdflow/features/keyframe_gate.hpp"

namespace rgbdflow::colour {
namespace {

PinholeCamera camera() {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 525.0;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

/// A wall at `z_m` in front of the depth camera, colour camera = depth camera.
RgbdFrame wall(double z_m) {
  RgbdFrame f;
  f.depth_camera = f.color_camera = camera();
  f.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(z_m));
  return f;
}

Eigen::Isometry3d sideways(double x_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = x_m;
  return T;
}

RelativePose motion(const Eigen::Isometry3d& T_prev_cur) {
  RelativePose r;
  r.T_ref_cur = T_prev_cur;
  return r;
}

TEST(KeyframeGate, DepthSamplesOnTheGridSkipInvalidAndFarDepth) {
  RgbdFrame f = wall(2.0);
  EXPECT_EQ(depth_samples(f, 16, 0.0).size(), 40u * 30u);
  f.depth(cv::Rect(0, 0, 320, 480)).setTo(0.0f);  // left half: no measurement
  EXPECT_EQ(depth_samples(f, 16, 0.0).size(), 20u * 30u);
  EXPECT_TRUE(depth_samples(f, 16, 1.5).empty());  // the wall is beyond 1.5 m
  const auto p = depth_samples(wall(2.0), 16, 0.0);
  EXPECT_NEAR(p.front().z(), 2.0, 1e-9);
  EXPECT_NEAR(p.front().x(), (8 - 319.5) * 2.0 / 525.0, 1e-9);  // eq. (1) at u = 8
}

TEST(KeyframeGate, OverlapOfAWallUnderSidewaysMotion) {
  const auto cam = camera();
  const auto points = depth_samples(wall(2.0), 16, 0.0);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_DOUBLE_EQ(predicted_overlap(points, I, cam, I), 1.0);
  // The view is 640 / 525 * 2 m = 2.438 m wide at 2 m: moving the camera by half of it
  // leaves half of the wall in view; by all of it, none.
  const double width_m = 640.0 / 525.0 * 2.0;
  EXPECT_NEAR(predicted_overlap(points, sideways(width_m / 2).inverse(), cam, I), 0.5, 0.026);
  EXPECT_DOUBLE_EQ(predicted_overlap(points, sideways(width_m * 1.01).inverse(), cam, I), 0.0);
  // Turned around: everything behind the camera.
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_DOUBLE_EQ(predicted_overlap(points, back, cam, I), 0.0);
  // The colour camera's extrinsics count: a colour camera a quarter view to the right.
  EXPECT_NEAR(predicted_overlap(points, I, cam, sideways(-width_m / 4)), 0.75, 0.026);
  EXPECT_DOUBLE_EQ(predicted_overlap({}, I, cam, I), 0.0);
}

TEST(KeyframeGate, NewKeyframeWhenTheAccumulatedMotionLeavesTooLittleOverlap) {
  KeyframeGateOptions o;
  o.min_tracked_share = 0.0;
  o.min_overlap = 0.7;
  o.max_gap = 0;
  KeyframeGate gate(o);
  const RgbdFrame f = wall(2.0);
  const auto first = gate.add(0, f, nullptr);
  EXPECT_TRUE(first.detect);
  EXPECT_EQ(first.reason, "first frame");
  // 0.1 m sideways per frame: the overlap falls by 0.1 / 2.438 = 4.1 % per frame and is
  // below 0.7 after 8 frames (0.672), not after 7 (0.713).
  std::vector<std::uint64_t> keyframes;
  for (std::uint64_t s = 1; s <= 20; ++s) {
    const auto m = motion(sideways(0.1));
    const auto d = gate.add(s, f, &m);
    EXPECT_EQ(d.seq, s);
    if (d.detect) {
      keyframes.push_back(s);
      EXPECT_LT(d.overlap, 0.7);
      EXPECT_NE(d.reason.find("overlap"), std::string::npos) << d.reason;
    } else {
      EXPECT_GE(d.overlap, 0.7);
      EXPECT_TRUE(d.reason.empty());
    }
  }
  EXPECT_EQ(keyframes, (std::vector<std::uint64_t>{8, 16}));  // the motion restarts at each keyframe
  EXPECT_EQ(gate.keyframes(), 3);
  EXPECT_EQ(gate.invalid_motions(), 0);
}

TEST(KeyframeGate, MaxGapMinGapAndUnknownMotion) {
  KeyframeGateOptions o;
  o.max_gap = 3;
  KeyframeGate gate(o);
  const RgbdFrame f = wall(2.0);
  const auto still = motion(Eigen::Isometry3d::Identity());
  std::vector<std::uint64_t> detected;
  for (std::uint64_t s = 0; s < 10; ++s)
    if (gate.add(s, f, s == 0 ? nullptr : &still).detect) detected.push_back(s);
  EXPECT_EQ(detected, (std::vector<std::uint64_t>{0, 3, 6, 9}));

  // An invalid motion: a keyframe (counted) by default; held with detect_on_invalid false.
  RelativePose bad = still;
  bad.valid = false;
  for (bool detect_on_invalid : {true, false}) {
    KeyframeGateOptions u;
    u.min_overlap = 0.5;
    u.detect_on_invalid = detect_on_invalid;
    u.min_gap = 2;
    KeyframeGate g(u);
    EXPECT_TRUE(g.add(0, f, nullptr).detect);
    EXPECT_FALSE(g.add(1, f, &bad).detect);  // min_gap: never sooner
    const auto d = g.add(2, f, &bad);
    EXPECT_EQ(d.detect, detect_on_invalid);
    if (detect_on_invalid) {
      EXPECT_EQ(d.reason, "depth motion not known");
    }
    EXPECT_EQ(g.invalid_motions(), 2);
  }
}

/// A view of `big` whose left edge is at column x0.
RgbdFrame view(const cv::Mat& big, int x0) {
  RgbdFrame f = wall(2.0);
  f.color = big(cv::Rect(x0, 0, 640, 480)).clone();
  return f;
}

TEST(KeyframeGate, TrackedCornerShareFallsAsTheViewMovesAndResetsAtEachKeyframe) {
  const cv::Mat big = test::textured_image(3);
  cv::Mat wide;
  cv::hconcat(std::vector<cv::Mat>{big, test::textured_image(4), test::textured_image(5)},
              wide);      // 1920 x 480
  KeyframeGateOptions o;  // KLT on (0.7), overlap off
  KeyframeGate gate(o);
  EXPECT_TRUE(gate.add(0, view(wide, 0), nullptr).detect);
  // 8 px per frame to the right: corners leave on the left; roughly (640 - 8 k) / 640
  // of them remain after k frames, below 0.7 from k = 24 on (a margin for the corners'
  // spread and KLT losses at the edge).
  std::vector<std::uint64_t> keyframes;
  double last = 1.0;
  for (std::uint64_t k = 1; k <= 60; ++k) {
    const auto d = gate.add(k, view(wide, static_cast<int>(8 * k)), nullptr);
    if (d.detect) {
      EXPECT_LT(d.tracked_share, 0.7) << k;
      EXPECT_NE(d.reason.find("tracked share"), std::string::npos) << d.reason;
      keyframes.push_back(k);
      last = 1.0;
    } else {
      EXPECT_LE(d.tracked_share, last + 1e-12) << k;  // never recovers between keyframes
      last = d.tracked_share;
    }
  }
  ASSERT_GE(keyframes.size(), 2u);
  EXPECT_GE(keyframes[0], 18u);
  EXPECT_LE(keyframes[0], 30u);
  EXPECT_GE(keyframes[1] - keyframes[0], 18u);
  EXPECT_EQ(gate.invalid_motions(), 0) << "the depth motion is not used with min_overlap 0";

  // A still view keeps every corner: no keyframe before max_gap.
  KeyframeGateOptions g;
  g.max_gap = 5;
  KeyframeGate still(g);
  std::vector<std::uint64_t> detected;
  for (std::uint64_t k = 0; k < 8; ++k) {
    const auto d = still.add(k, view(wide, 0), nullptr);
    if (k > 0 && !d.detect) {
      EXPECT_DOUBLE_EQ(d.tracked_share, 1.0);
    }
    if (d.detect) detected.push_back(k);
  }
  EXPECT_EQ(detected, (std::vector<std::uint64_t>{0, 5}));
}

TEST(KeyframeGate, RejectsOptionsOutOfRange) {
  KeyframeGateOptions o;
  o.min_overlap = 1.5;
  EXPECT_THROW(KeyframeGate{o}, std::invalid_argument);
  o = {};
  o.min_tracked_share = -0.1;
  EXPECT_THROW(KeyframeGate{o}, std::invalid_argument);
  o = {};
  o.klt_levels = 0;
  EXPECT_THROW(KeyframeGate{o}, std::invalid_argument);
  o = {};
  o.min_gap = 0;
  EXPECT_THROW(KeyframeGate{o}, std::invalid_argument);
}

}  // namespace
}  // namespace rgbdflow::colour
