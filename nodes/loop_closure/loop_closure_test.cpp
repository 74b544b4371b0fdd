// The loop_closure node through its plugin: one RelativePose per frame in seq order, a
// revisit of the synthetic room found with the true relative pose, min_gap_frames
// respected, and the end-of-stream report with the counts.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/loop_closure/testing/room_keyframes.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

// What the matcher emits: keyframes at the visits' seqs, a non-keyframe after each.
void push_visits(Harness& h, const loop::testing::RoomVisits& visits) {
  for (const auto& [seq, T] : visits.poses) {
    for (const std::uint64_t s : {seq, seq + 1}) {
      auto m = std::make_shared<Matches>();
      m->cur_seq = s;
      m->keyframe = s == seq;
      if (m->keyframe) m->cur = std::make_shared<const Features>(loop::testing::keyframe(T, seq));
      Header hd;
      hd.seq = s;
      h.push("matches", std::shared_ptr<const Matches>(std::move(m)), hd);
    }
  }
}

TEST(LoopClosureNode, FindsTheRevisitAndAnswersEveryFrame) {
  const loop::testing::RoomVisits visits;
  Harness h("loop_closure");
  push_visits(h, visits);
  h.run();
  const auto out = h.outputs<RelativePose>("loop");
  ASSERT_EQ(out.size(), 8u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(h.packets("loop")[i].header().seq, out[i]->cur_seq);
    EXPECT_EQ(out[i]->valid, out[i]->cur_seq == 100) << out[i]->cur_seq << ": " << out[i]->status;
  }
  EXPECT_EQ(out[1]->status, "not a keyframe");
  EXPECT_EQ(out[0]->status, "no candidate");
  const RelativePose& loop = *out[6];
  EXPECT_EQ(loop.ref_seq, 0u);
  const Eigen::Isometry3d truth = visits.poses[0].second.inverse() * visits.poses[3].second;
  const Eigen::Isometry3d err = truth.inverse() * loop.T_ref_cur;
  EXPECT_LT(err.translation().norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / M_PI, 0.2);
  EXPECT_GT(loop.inliers, 1000);
  EXPECT_GT(loop.information.trace(), 0);
  const auto report = h.outputs<Report>("report");
  ASSERT_EQ(report.size(), 1u);
  EXPECT_EQ(report[0]->name, "loop_closure");
  EXPECT_NE(report[0]->json.find("\"loops\": 1"), std::string::npos) << report[0]->json;
  EXPECT_NE(report[0]->markdown.find("keyframe 100 vs 0"), std::string::npos) << report[0]->markdown;
}

TEST(LoopClosureNode, MinGapFramesKeepsRecentKeyframesOut) {
  const loop::testing::RoomVisits visits;
  Harness h("loop_closure", {{"min_gap_frames", std::int64_t{101}}});
  push_visits(h, visits);
  h.run();
  const auto out = h.outputs<RelativePose>("loop");
  ASSERT_EQ(out.size(), 8u);
  for (const auto& r : out) EXPECT_FALSE(r->valid) << r->cur_seq;
  EXPECT_EQ(out[6]->status, "no candidate");
}

}  // namespace
}  // namespace rgbdflow
