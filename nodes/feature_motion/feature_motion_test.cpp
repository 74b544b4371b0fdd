// The feature_motion node through its plugin: one motion per frame (the first invalid,
// the others against their keyframe within millimetres of the truth) and the report.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"

namespace rgbdflow {
namespace {

TEST(FeatureMotionNode, OneMotionPerFrameAndTheReport) {
  const auto frames = colour::testing::render(5);
  const auto matches = colour::testing::matches_of(colour::testing::features_of(frames), 2);
  Harness h("feature_motion", {{"min_inliers", std::int64_t{20}}});
  for (const auto& m : matches) {
    Header hd;
    hd.seq = m->cur_seq;
    h.push("matches", m, hd);
  }
  h.run();
  const auto motions = h.outputs<RelativePose>("motion");
  ASSERT_EQ(motions.size(), 5u);
  EXPECT_FALSE(motions[0]->valid);
  for (std::size_t i = 1; i < motions.size(); ++i) {
    const RelativePose& r = *motions[i];
    ASSERT_TRUE(r.valid) << i << ": " << r.status;
    EXPECT_EQ(r.cur_seq, i);
    EXPECT_EQ(r.ref_seq, matches[i]->ref_seq);
    EXPECT_FALSE(r.up_to_scale);
    const Eigen::Isometry3d truth =
        frames[r.ref_seq].T_world_camera_gt->inverse() * *frames[i].T_world_camera_gt;
    EXPECT_LT((truth.inverse() * r.T_ref_cur).translation().norm(), 0.005) << i;
    EXPECT_GE(r.inliers, 20);
  }
  const auto reports = h.outputs<Report>("report");
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0]->name, "feature_motion");
  EXPECT_NE(reports[0]->json.find("\"accepted\": 4"), std::string::npos) << reports[0]->json;
}

}  // namespace
}  // namespace rgbdflow
