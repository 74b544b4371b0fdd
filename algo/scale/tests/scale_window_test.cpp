// The window of keyframe pairs the scale is estimated over, on plain types.
#include "rgbdflow/scale/scale_window.hpp"

#include <gtest/gtest.h>

#include "rgbdflow/rigid/testing/synthetic_sets.hpp"

namespace rgbdflow::mapping {
namespace {

TiePoints pair_ties(std::uint64_t ref, std::uint64_t cur, const std::string& chain, unsigned seed,
                    const Eigen::Isometry3d& T_sfm_cur) {
  // Depth in the ref keyframe's camera = scale 2 x SFM expressed in that camera.
  const auto s = test::make_sets(200, 0.0, 2.0, Eigen::Isometry3d::Identity(), seed);
  TiePoints t;
  t.ref_seq = ref;
  t.cur_seq = cur;
  t.sfm_frame = chain;
  t.T_sfm_cur = T_sfm_cur;
  t.depth = s.depth;
  t.sfm = s.sfm;
  return t;
}

TEST(ScaleWindow, AccumulatesAChainAndPlacesDepthInItsMetricFrame) {
  ScaleWindow w({}, {});
  Eigen::Isometry3d T01 = Eigen::Isometry3d::Identity();
  T01.translation() = Eigen::Vector3d(0.5, 0, 0);  // keyframe 1 in the SFM frame (SFM units)
  const auto a = w.add(pair_ties(0, 1, "sfm/0", 1, T01));
  ASSERT_TRUE(a);
  ASSERT_TRUE(a->scale.valid) << a->scale.status;
  EXPECT_NEAR(a->scale.scale, 2.0, 1e-9);
  EXPECT_EQ(a->tie_points.depth_frame, "sfm_metric");
  EXPECT_EQ(w.pairs(), 1u);
  // The second pair's depth points (camera of keyframe 1) are moved by keyframe 1's
  // scaled SFM pose into the chain's metric frame.
  const TiePoints second = pair_ties(1, 2, "sfm/0", 2, T01 * T01);
  const auto b = w.add(second);
  ASSERT_TRUE(b);
  EXPECT_EQ(w.pairs(), 2u);
  ASSERT_EQ(b->tie_points.depth.size(), 400u);
  ASSERT_EQ(b->tie_points.sfm.size(), 400u);
  EXPECT_LT((b->tie_points.depth[200] - (second.depth[0] + Eigen::Vector3d(1.0, 0, 0))).norm(), 1e-9);
  EXPECT_NE(b->scale.status.find("over 2 pairs"), std::string::npos) << b->scale.status;
  // A new chain starts a new window.
  const auto c = w.add(pair_ties(5, 6, "sfm/5", 3, T01));
  ASSERT_TRUE(c);
  EXPECT_EQ(w.pairs(), 1u);
  EXPECT_EQ(w.chain(), "sfm/5");
  // A pair whose ref keyframe has no pose in the chain is refused with the reason.
  std::string why;
  EXPECT_FALSE(w.add(pair_ties(9, 10, "sfm/5", 4, T01), &why));
  EXPECT_NE(why.find("keyframe 9 has no SFM pose in chain sfm/5"), std::string::npos) << why;
}

TEST(ScaleWindow, WindowKeepsTheLastPairs) {
  ScaleWindowOptions o;
  o.window = 1;
  ScaleWindow w(o, {});
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  ASSERT_TRUE(w.add(pair_ties(0, 1, "sfm/0", 1, I)));
  const auto b = w.add(pair_ties(1, 2, "sfm/0", 2, I));
  ASSERT_TRUE(b);
  EXPECT_EQ(w.pairs(), 1u);
  EXPECT_EQ(b->tie_points.sfm.size(), 200u);
}

}  // namespace
}  // namespace rgbdflow::mapping
