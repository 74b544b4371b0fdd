// The matcher node through its plugin: one Matches per frame and the keyframes chosen
// on SIFT features of ray-cast frames with known motion.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"

namespace rgbdflow {
namespace {

TEST(MatcherNode, EmitsOnePerFrameAndSelectsKeyframes) {
  const auto features = colour::testing::features_of(colour::testing::render(7));
  Harness h("matcher", {{"keyframe_max_gap", std::int64_t{3}}, {"keyframe_share", 0.05}});
  for (const auto& f : features) {
    Header hd;
    hd.seq = f->seq;
    h.push("features", f, hd);
  }
  h.run();
  const auto matches = h.outputs<Matches>("matches");
  ASSERT_EQ(matches.size(), 7u);
  std::vector<std::uint64_t> keyframes;
  for (const auto& m : matches) {
    if (m->keyframe) keyframes.push_back(m->cur_seq);
    if (m->cur_seq == 0) {
      EXPECT_FALSE(m->valid);
      EXPECT_EQ(m->status, "first keyframe");
      continue;
    }
    EXPECT_TRUE(m->valid);
    EXPECT_GE(m->candidates, m->after_ratio);
    EXPECT_GE(m->after_ratio, m->after_mutual);
    EXPECT_EQ(static_cast<int>(m->matches.size()), m->after_mutual);
    EXPECT_GT(m->after_mutual, 200);
    EXPECT_EQ(m->ref_seq, m->cur_seq <= 3 ? 0u : 3u);
  }
  EXPECT_EQ(keyframes, (std::vector<std::uint64_t>{0, 3, 6}));
}

TEST(MatcherNode, BruteForceChoiceIsAccepted) {
  const auto features = colour::testing::features_of(colour::testing::render(2));
  Harness h("matcher", {{"algorithm", std::string("bf")}, {"mutual", false}});
  for (const auto& f : features) {
    Header hd;
    hd.seq = f->seq;
    h.push("features", f, hd);
  }
  h.run();
  const auto matches = h.outputs<Matches>("matches");
  ASSERT_EQ(matches.size(), 2u);
  EXPECT_EQ(matches[1]->after_mutual, matches[1]->after_ratio);  // mutual check off
  EXPECT_GT(matches[1]->matches.size(), 200u);
}

}  // namespace
}  // namespace rgbdflow
