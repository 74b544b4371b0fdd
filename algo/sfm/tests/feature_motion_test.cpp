// Metric frame-to-keyframe motion from matched keypoints with depth, on ray-cast RGB-D
// frames of the plane scene with known motion: every frame against its keyframe within
// a few millimetres and a tenth of a degree of the truth, the same bits on a second
// run, and refusals with their reason (no reference, no depth, too few inliers).
#include <gtest/gtest.h>

#include <cstring>

#include "rgbdflow/sfm/feature_motion.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"

namespace rgbdflow::colour {
namespace {

Eigen::Isometry3d depth_truth(const std::vector<RgbdFrame>& f, std::uint64_t a, std::uint64_t b) {
  return f[a].T_world_camera_gt->inverse() * *f[b].T_world_camera_gt;
}

TEST(FeatureMotion, EachFrameAgainstItsKeyframeMatchesTheTruth) {
  const auto frames = testing::render(7);
  const auto matches = testing::matches_of(testing::features_of(frames), 3);
  FeatureMotionEstimator fm;
  int valid = 0;
  for (const auto& m : matches) {
    const FeatureMotion r = fm.estimate(*m);
    if (m->cur_seq == 0) {
      EXPECT_FALSE(r.valid);  // the first frame: nothing to estimate, not a refusal
      continue;
    }
    ASSERT_TRUE(r.valid) << m->cur_seq << ": " << r.status;
    ++valid;
    const Eigen::Isometry3d d = depth_truth(frames, m->ref_seq, m->cur_seq).inverse() * r.T_ref_cur;
    EXPECT_LT(d.translation().norm(), 0.005) << m->ref_seq << "->" << m->cur_seq;
    EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI, 0.1) << m->ref_seq << "->" << m->cur_seq;
    EXPECT_GE(r.inliers, 25);
    EXPECT_LE(r.inliers, r.with_depth);
    EXPECT_GT(r.information.trace(), 0);
    EXPECT_EQ(r.status, "ok");
  }
  EXPECT_EQ(valid, 6);
  EXPECT_EQ(fm.counts().accepted, 6);
  EXPECT_EQ(fm.counts().pairs, 6);
  ASSERT_EQ(fm.counts().gt_translation_error_m.size(), 6u);  // the rendered frames carry their truth
  EXPECT_NE(fm.counts().summary().find("against the ground truth (6)"), std::string::npos)
      << fm.counts().summary();
  // Seeded: a second estimator gives the same bits.
  FeatureMotionEstimator again;
  for (const auto& m : matches) {
    const FeatureMotion a = FeatureMotionEstimator().estimate(*m), b = again.estimate(*m);
    const Eigen::Matrix4d A = a.T_ref_cur.matrix(), B = b.T_ref_cur.matrix();
    EXPECT_EQ(std::memcmp(A.data(), B.data(), sizeof(double) * 16), 0) << m->cur_seq;
  }
}

TEST(FeatureMotion, RefusesWithTheReason) {
  auto frames = testing::render(3);
  const auto features = testing::features_of(frames);
  const auto matches = testing::matches_of(features, 3);
  // No depth in the current frame.
  Matches no_depth = *matches[2];
  auto f = std::make_shared<Features>(*no_depth.cur);
  auto frame = std::make_shared<RgbdFrame>(*f->frame);
  frame->depth = cv::Mat();
  f->frame = frame;
  no_depth.cur = f;
  FeatureMotionEstimator fm;
  const FeatureMotion r = fm.estimate(no_depth);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.reason, "no depth");
  // A requirement no pair meets.
  FeatureMotionOptions o;
  o.min_inliers = 100000;
  FeatureMotionEstimator strict(o);
  const FeatureMotion s = strict.estimate(*matches[2]);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, "few matches with depth");
  EXPECT_NE(s.status.find("< 100000"), std::string::npos) << s.status;
  EXPECT_EQ(strict.counts().refused.at("few matches with depth"), 1);
  EXPECT_NE(strict.counts().summary().find("refused: few matches with depth 1"), std::string::npos)
      << strict.counts().summary();
}

}  // namespace
}  // namespace rgbdflow::colour
