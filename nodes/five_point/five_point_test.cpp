// The five_point node through its plugin: keyframe motion of ray-cast frames with known
// motion (inputs from the matcher's algorithm), the depth-aided prior, and degenerate input.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"
#include "rgbdflow/sfm/testing/synthetic_pair.hpp"

namespace rgbdflow {
namespace {

using colour::testing::direction_error_deg;
using colour::testing::rotation_error_deg;

Header header_of(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  return h;
}

TEST(FivePointNode, RecoversKnownMotionOfKeyframePairs) {
  const auto frames = colour::testing::render(7);
  const auto matches = colour::testing::matches_of(colour::testing::features_of(frames), 3);
  Harness h("five_point");
  for (const auto& m : matches) h.push("matches", m, header_of(m->cur_seq));
  h.run();
  const auto poses = h.outputs<RelativePose>("pose");
  const auto inliers = h.outputs<Matches>("inliers");
  ASSERT_EQ(poses.size(), 7u);
  ASSERT_EQ(inliers.size(), 7u);
  int valid = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto& pose = poses[i];
    EXPECT_TRUE(pose->up_to_scale);
    if (pose->cur_seq == 1 || pose->cur_seq == 2) {
      EXPECT_FALSE(pose->valid);
      EXPECT_EQ(pose->status, "not a keyframe");
    }
    EXPECT_EQ(inliers[i]->valid, pose->valid);
    if (!pose->valid) continue;
    ++valid;
    const Eigen::Isometry3d truth = colour::testing::colour_truth(frames, pose->ref_seq, pose->cur_seq);
    EXPECT_LT(rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()), 0.1) << pose->cur_seq;
    EXPECT_LT(direction_error_deg(pose->T_ref_cur.translation(), truth.translation()), 1.0) << pose->cur_seq;
    EXPECT_NEAR(pose->T_ref_cur.translation().norm(), 1.0, 1e-9);
    EXPECT_GT(pose->inliers, 100);
    EXPECT_EQ(static_cast<int>(inliers[i]->matches.size()), pose->inliers);
  }
  EXPECT_EQ(valid, 2);
}

TEST(FivePointNode, MetricPriorRejectsMatchesBeforeRansac) {
  const auto frames = colour::testing::render(4);
  const auto matches = colour::testing::matches_of(colour::testing::features_of(frames), 3);
  ASSERT_TRUE(matches[3]->keyframe);
  RelativePose prior;  // truth, depth camera, against the keyframe
  prior.ref_seq = 0;
  prior.cur_seq = 3;
  prior.T_ref_cur = frames[0].T_world_camera_gt->inverse() * *frames[3].T_world_camera_gt;
  Harness h("five_point", {{"prior_threshold_px", 4.0}});
  h.push("matches", matches[3], header_of(3));
  h.push("prior", prior, header_of(3));
  h.run();
  const auto pose = h.outputs<RelativePose>("pose").at(0);
  ASSERT_TRUE(pose->valid) << pose->status;
  const auto pos = pose->status.find("prior rejected ");
  ASSERT_NE(pos, std::string::npos) << pose->status;
  EXPECT_LT(std::stoi(pose->status.substr(pos + 15)), pose->inliers / 10) << pose->status;
}

TEST(FivePointNode, FewerThanFiveMatchesIsReported) {
  const auto matches =
      colour::testing::matches_of(colour::testing::features_of(colour::testing::render(2)), 1);
  auto few = std::make_shared<Matches>(*matches[1]);
  ASSERT_TRUE(few->keyframe);
  few->matches.resize(4);
  Harness h("five_point");
  h.push("matches", std::shared_ptr<const Matches>(few), header_of(1));
  h.run();
  const auto pose = h.outputs<RelativePose>("pose").at(0);
  EXPECT_FALSE(pose->valid);
  EXPECT_NE(pose->status.find("fewer than 5"), std::string::npos) << pose->status;
  EXPECT_FALSE(h.outputs<Matches>("inliers").at(0)->valid);
}

}  // namespace
}  // namespace rgbdflow
