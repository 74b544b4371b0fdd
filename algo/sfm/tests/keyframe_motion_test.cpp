// The five_point stage on plain types: the prior chain and the estimate of a keyframe
// pair from Matches built on synthetic correspondences with known motion.
#include <gtest/gtest.h>

#include "rgbdflow/sfm/keyframe_motion.hpp"
#include "rgbdflow/sfm/testing/synthetic_pair.hpp"

namespace rgbdflow::colour {
namespace {

using testing::direction_error_deg;
using testing::make_motion;
using testing::make_pair;
using testing::rotation_error_deg;

Matches frame_matches(std::uint64_t ref, std::uint64_t cur, bool keyframe) {
  Matches m;
  m.ref_seq = ref;
  m.cur_seq = cur;
  m.keyframe = keyframe;
  return m;
}

RelativePose prior(std::uint64_t ref, std::uint64_t cur, double x) {
  RelativePose p;
  p.ref_seq = ref;
  p.cur_seq = cur;
  p.T_ref_cur.translation() = Eigen::Vector3d(x, 0, 0);
  return p;
}

TEST(PriorChain, ChainsPerFramePriorsToTheKeyframeAndRestartsAtKeyframes) {
  PriorChain chain;
  EXPECT_FALSE(chain.add(frame_matches(0, 0, true), nullptr));  // first keyframe, no prior
  const RelativePose p01 = prior(0, 1, 0.1), p12 = prior(1, 2, 0.2), p23 = prior(2, 3, 0.3);
  const auto a = chain.add(frame_matches(0, 1, false), &p01);  // against the keyframe directly
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->translation().x(), 0.1, 1e-12);
  const auto b = chain.add(frame_matches(0, 2, false), &p12);  // chained 0 -> 1 -> 2
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->translation().x(), 0.3, 1e-12);
  const auto c = chain.add(frame_matches(0, 3, true), &p23);  // 3 becomes the keyframe
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->translation().x(), 0.6, 1e-12);
  const RelativePose p34 = prior(3, 4, 0.4), p56 = prior(5, 6, 0.6);
  const auto d = chain.add(frame_matches(3, 4, false), &p34);  // the chain restarted at 3
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->translation().x(), 0.4, 1e-12);
  EXPECT_FALSE(chain.add(frame_matches(3, 5, false), nullptr));  // a gap breaks the chain
  EXPECT_FALSE(chain.add(frame_matches(3, 6, false), &p56));
  RelativePose up_to_scale = prior(3, 7, 1.0);
  up_to_scale.up_to_scale = true;
  EXPECT_FALSE(chain.add(frame_matches(3, 7, false), &up_to_scale));  // SFM motion is not a prior
}

/// Matches whose keypoint i of ref and cur are the synthetic pair's point i.
Matches pair_matches(const testing::SyntheticPair& p) {
  auto ref = std::make_shared<Features>(), cur = std::make_shared<Features>();
  for (std::size_t i = 0; i < p.ref_px.size(); ++i) {
    ref->keypoints.emplace_back(static_cast<float>(p.ref_px[i].x), static_cast<float>(p.ref_px[i].y), 1.f);
    cur->keypoints.emplace_back(static_cast<float>(p.cur_px[i].x), static_cast<float>(p.cur_px[i].y), 1.f);
  }
  cur->camera = {640, 480, p.K(0, 0), p.K(1, 1), p.K(0, 2), p.K(1, 2)};
  ref->camera = cur->camera;
  Matches m = frame_matches(0, 5, true);
  m.ref = ref;
  m.cur = cur;
  m.candidates = 7;
  for (int i = 0; i < static_cast<int>(p.ref_px.size()); ++i) m.matches.push_back({i, i, 1.f});
  return m;
}

TEST(KeyframeMotion, RecoversTheMotionOfAKeyframePairAndKeepsTheInlierMatches) {
  const auto T = make_motion(3.0, -1.5, 0.7, Eigen::Vector3d(0.12, -0.03, 0.05));
  const auto p = make_pair(T, 300, 0.3, 0.3, 21);
  const Matches m = pair_matches(p);
  const KeyframeMotion r = estimate_keyframe_motion(m, std::nullopt, {}, {}, {});
  ASSERT_TRUE(r.pose.valid) << r.pose.status;
  EXPECT_TRUE(r.pose.up_to_scale);
  EXPECT_EQ(r.pose.ref_seq, 0u);
  EXPECT_EQ(r.pose.cur_seq, 5u);
  const Eigen::Isometry3d T_ref_cur = T.inverse();
  EXPECT_LT(rotation_error_deg(r.pose.T_ref_cur.rotation(), T_ref_cur.rotation()), 0.1);
  EXPECT_LT(direction_error_deg(r.pose.T_ref_cur.translation(), T_ref_cur.translation()), 1.0);
  EXPECT_TRUE(r.inliers.valid);
  EXPECT_EQ(static_cast<int>(r.inliers.matches.size()), r.pose.inliers);
  EXPECT_EQ(r.inliers.candidates, 7);
  EXPECT_EQ(r.inliers.ref, m.ref);
  int outliers_kept = 0;
  for (const auto& x : r.inliers.matches) outliers_kept += p.outlier[static_cast<std::size_t>(x.ref)] ? 1 : 0;
  EXPECT_LT(outliers_kept, 5);
  // Without a frame (no depth) the prior cannot reject anything: the status says nothing of it.
  const KeyframeMotion with_prior = estimate_keyframe_motion(m, T_ref_cur, {}, {}, {});
  EXPECT_EQ(with_prior.pose.status.find("prior"), std::string::npos);
}

TEST(KeyframeMotion, NonKeyframesAndInvalidMatchesGiveTheirReason) {
  const auto p = make_pair(make_motion(1, 0, 0, {0.1, 0, 0}), 50, 0.0, 0.0, 22);
  Matches m = pair_matches(p);
  m.keyframe = false;
  const KeyframeMotion a = estimate_keyframe_motion(m, std::nullopt, {}, {}, {});
  EXPECT_FALSE(a.pose.valid);
  EXPECT_EQ(a.pose.status, "not a keyframe");
  EXPECT_FALSE(a.inliers.valid);
  EXPECT_EQ(a.inliers.status, "not a keyframe");
  EXPECT_TRUE(a.inliers.matches.empty());
  m.valid = false;
  m.status = "first keyframe";
  EXPECT_EQ(estimate_keyframe_motion(m, std::nullopt, {}, {}, {}).pose.status, "first keyframe");
}

}  // namespace
}  // namespace rgbdflow::colour
