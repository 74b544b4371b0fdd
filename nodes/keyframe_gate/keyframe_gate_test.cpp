// The keyframe_gate node through its plugin on ray-cast frames with their true motion:
// one decision per frame, the first detected, keyframes as the overlap falls, and the
// counted frames without a depth motion.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"
#include "camera_header.hpp"

namespace rgbdflow {

using test::camera_header;
namespace {

RelativePose true_motion(const std::vector<RgbdFrame>& f, std::size_t i) {
  RelativePose r;
  r.ref_seq = i == 0 ? 0 : i - 1;
  r.cur_seq = i;
  if (i > 0) r.T_ref_cur = f[i - 1].T_world_camera_gt->inverse() * *f[i].T_world_camera_gt;
  return r;
}

TEST(KeyframeGateNode, DecidesEveryFrameFromTheDepthMotion) {
  const auto frames = colour::testing::render(12);
  for (double min_overlap : {0.0, 1.0}) {
    Harness h("keyframe_gate",
              {{"min_tracked_share", 0.0}, {"min_overlap", min_overlap}, {"max_gap", std::int64_t{5}}});
    for (std::size_t i = 0; i < frames.size(); ++i) {
      h.push("frame", frames[i], camera_header(i));
      h.push("relative", true_motion(frames, i), camera_header(i));
    }
    h.run();
    const auto d = h.outputs<DetectDecision>("decision");
    ASSERT_EQ(d.size(), frames.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      EXPECT_EQ(d[i]->seq, i);
      EXPECT_EQ(d[i]->detect, !d[i]->reason.empty());
    }
    EXPECT_EQ(d[0]->reason, "first frame");
    for (std::size_t i = 1; i < d.size(); ++i) {
      if (min_overlap > 0) {
        EXPECT_LT(d[i]->overlap, 1.0) << "the arc moves the view on every frame";
      }
      // min_overlap 0 (off): only the gap (every 5th frame); 1: every frame is a keyframe.
      EXPECT_EQ(d[i]->detect, min_overlap > 0.5 || i % 5 == 0) << i;
      EXPECT_DOUBLE_EQ(d[i]->tracked_share, 1.0) << "KLT off";
    }
    EXPECT_TRUE(h.warnings().empty());
  }
}

TEST(KeyframeGateNode, TracksTheKeyframeCornersByDefault) {
  const auto frames = colour::testing::render(12);
  Harness h("keyframe_gate");
  for (std::size_t i = 0; i < frames.size(); ++i) h.push("frame", frames[i], camera_header(i));
  h.run();
  const auto d = h.outputs<DetectDecision>("decision");
  ASSERT_EQ(d.size(), frames.size());
  EXPECT_TRUE(d[0]->detect);
  for (std::size_t i = 1; i < d.size(); ++i) {
    EXPECT_GT(d[i]->tracked_share, 0.0) << i;
    EXPECT_LE(d[i]->tracked_share, 1.0) << i;
    EXPECT_EQ(d[i]->detect, d[i]->tracked_share < 0.7) << i;  // default min_tracked_share, max_gap 30
  }
  EXPECT_TRUE(h.warnings().empty()) << "no depth motion needed with min_overlap 0";
}

TEST(KeyframeGateNode, WithoutDepthMotionEveryFrameIsDetectedAndCounted) {
  const auto frames = colour::testing::render(4);
  Harness h("keyframe_gate", {{"min_tracked_share", 0.0}, {"min_overlap", 0.5}});
  for (std::size_t i = 0; i < frames.size(); ++i) h.push("frame", frames[i], camera_header(i));
  h.run();
  const auto d = h.outputs<DetectDecision>("decision");
  ASSERT_EQ(d.size(), 4u);
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_EQ(d[i]->reason, "depth motion not known") << i;
  ASSERT_EQ(h.warnings().size(), 1u);
  EXPECT_NE(h.warnings()[0].find("3 frames without a valid depth motion"), std::string::npos)
      << h.warnings()[0];
}

}  // namespace
}  // namespace rgbdflow
