// The SFM chain on plain types: three keyframes seeing the same exact points; pairs
// (0,1) and (1,2) are linked into one SFM frame with the true baseline ratio.
#include <gtest/gtest.h>

#include <random>

#include "rgbdflow/sfm/sfm_chain.hpp"
#include "rgbdflow/sfm/testing/synthetic_pair.hpp"

namespace rgbdflow::colour {
namespace {

struct Views {
  std::vector<Eigen::Isometry3d> T_cam_world;
  std::vector<std::shared_ptr<const Features>> features;
};

/// Keyframes k = 0..n-1 on a line (baselines 8 cm and 12 cm ...), exact projections of
/// the same points; keypoint i of every keyframe is point i.
Views make_views(int n_points, const std::vector<double>& x_m) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), zz(2.0, 4.0);
  const Eigen::Matrix3d K = testing::test_K();
  std::vector<Eigen::Vector3d> X;
  for (int i = 0; i < n_points; ++i) X.emplace_back(xy(rng), 0.6 * xy(rng), zz(rng));
  Views v;
  for (std::size_t k = 0; k < x_m.size(); ++k) {
    Eigen::Isometry3d T = testing::make_motion(0.4 * static_cast<double>(k), 0, 0, Eigen::Vector3d::Zero());
    T.translation() = -T.linear() * Eigen::Vector3d(x_m[k], 0.01 * static_cast<double>(k), 0);
    v.T_cam_world.push_back(T);
    auto f = std::make_shared<Features>();
    f->camera = {640, 480, K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
    f->seq = k;
    for (const auto& p : X) {
      const Eigen::Vector3d y = K * (T * p);
      f->keypoints.emplace_back(static_cast<float>(y.x() / y.z()), static_cast<float>(y.y() / y.z()), 1.f);
    }
    v.features.push_back(f);
  }
  return v;
}

Matches pair(const Views& v, std::size_t a, std::size_t b) {
  Matches m;
  m.ref_seq = a;
  m.cur_seq = b;
  m.keyframe = true;
  m.ref = v.features[a];
  m.cur = v.features[b];
  for (int i = 0; i < static_cast<int>(m.ref->size()); ++i) m.matches.push_back({i, i, 0.f});
  return m;
}

RelativePose unit_pose(const Views& v, std::size_t a, std::size_t b) {
  RelativePose p;
  p.ref_seq = a;
  p.cur_seq = b;
  p.up_to_scale = true;
  p.T_ref_cur = v.T_cam_world[a] * v.T_cam_world[b].inverse();
  p.T_ref_cur.translation().normalize();
  return p;
}

SfmChainOptions exact() {
  SfmChainOptions o;
  o.keypoint_offset_px = 0;  // exact projections: no detector bias to remove
  return o;
}

TEST(SfmChain, LinksPairsIntoOneFrameWithTheTrueScaleRatio) {
  const Views v = make_views(200, {0.0, 0.08, 0.20});
  SfmChain chain(exact(), {}, {});
  const auto a = chain.add(pair(v, 0, 1), unit_pose(v, 0, 1));
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->warning.empty());
  EXPECT_EQ(a->tie_points.sfm_frame, "sfm/0");
  EXPECT_NEAR(a->tie_points.T_sfm_cur.translation().norm(), 1.0, 1e-9);  // first pair: unit baseline
  // No depth image: every point is SFM-only, and the cloud holds them all.
  EXPECT_TRUE(a->tie_points.sfm.empty());
  EXPECT_GT(a->tie_points.sfm_only.size(), 150u);
  EXPECT_EQ(a->cloud.points.size(), a->tie_points.sfm_only.size());
  EXPECT_EQ(a->cloud.frame, "sfm/0");
  EXPECT_GT(chain.live_tracks(), 150u);

  const auto b = chain.add(pair(v, 1, 2), unit_pose(v, 1, 2));
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->warning.empty()) << b->warning;
  EXPECT_EQ(b->tie_points.sfm_frame, "sfm/0");
  // One scale over the chain: |c2 - c0| / |c1 - c0| as in the truth.
  const auto centre = [&](std::size_t k) -> Eigen::Vector3d {
    return v.T_cam_world[k].inverse().translation();
  };
  const double truth = (centre(2) - centre(0)).norm() / (centre(1) - centre(0)).norm();
  EXPECT_NEAR(b->tie_points.T_sfm_cur.translation().norm(), truth, 1e-6 * truth);
  // Its points are in the chain's frame and scale: they match the first pair's points
  // of the same features (the cloud of the first pair, in input order), up to the float
  // keypoints' rounding (relative 1e-5).
  ASSERT_EQ(b->cloud.points.size(), a->cloud.points.size());
  double worst = 0;
  for (std::size_t i = 0; i < a->cloud.points.size(); ++i)
    worst = std::max(worst, static_cast<double>((b->cloud.points[i] - a->cloud.points[i]).norm() /
                                                a->cloud.points[i].norm()));
  EXPECT_LT(worst, 1e-5);
}

TEST(SfmChain, PairModeAndBrokenChainsStartNewFrames) {
  const Views v = make_views(100, {0.0, 0.08, 0.20, 0.30});
  SfmChainOptions pair_mode = exact();
  pair_mode.sfm_frame = SfmChainOptions::Frame::kPair;
  SfmChain per_pair(pair_mode, {}, {});
  ASSERT_TRUE(per_pair.add(pair(v, 0, 1), unit_pose(v, 0, 1)));
  const auto second = per_pair.add(pair(v, 1, 2), unit_pose(v, 1, 2));
  ASSERT_TRUE(second);
  EXPECT_EQ(second->tie_points.sfm_frame, "sfm/1");
  EXPECT_NEAR(second->tie_points.T_sfm_cur.translation().norm(), 1.0, 1e-9);

  SfmChain chain(exact(), {}, {});
  ASSERT_TRUE(chain.add(pair(v, 0, 1), unit_pose(v, 0, 1)));
  // Pair (2, 3) does not share a keyframe with (0, 1): a new chain at 2, silently.
  const auto c = chain.add(pair(v, 2, 3), unit_pose(v, 2, 3));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->tie_points.sfm_frame, "sfm/2");
  // Too few common tracks to link (3, ...) after (2, 3): a new chain, with a warning.
  SfmChainOptions strict = exact();
  strict.min_common_tracks = 1000;
  SfmChain few(strict, {}, {});
  ASSERT_TRUE(few.add(pair(v, 0, 1), unit_pose(v, 0, 1)));
  const auto d = few.add(pair(v, 1, 2), unit_pose(v, 1, 2));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->tie_points.sfm_frame, "sfm/1");
  EXPECT_NE(d->warning.find("common tracks, new SFM chain"), std::string::npos) << d->warning;
}

TEST(SfmChain, InvalidPairsGiveNothing) {
  const Views v = make_views(50, {0.0, 0.08});
  SfmChain chain(exact(), {}, {});
  RelativePose invalid = unit_pose(v, 0, 1);
  invalid.valid = false;
  EXPECT_FALSE(chain.add(pair(v, 0, 1), invalid));
  Matches not_keyframe = pair(v, 0, 1);
  not_keyframe.keyframe = false;
  EXPECT_FALSE(chain.add(not_keyframe, unit_pose(v, 0, 1)));
}

}  // namespace
}  // namespace rgbdflow::colour
