// LoopDetector on rendered RGB-D frames of the synthetic room (Kinect-like depth noise
// and quantisation, procedural textures) with known poses: a revisit is found with the
// true relative pose; a view of another part of the room (the same materials, other
// texture) and keyframes closer than min_gap_frames are not; the result is the same on
// every run.
#include <gtest/gtest.h>

#include <memory>

#include "rgbdflow/loop_closure/loop_detector.hpp"
#include "rgbdflow/loop_closure/testing/room_keyframes.hpp"

namespace rgbdflow::loop {
namespace {

using testing::keyframe;
using testing::RoomVisits;

LoopOptions options() { return {}; }

TEST(LoopDetector, FindsARevisitWithTheTrueRelativePose) {
  const RoomVisits s;
  LoopDetector det(options());
  LoopResult last;
  for (const auto& [seq, T] : s.poses) last = det.add(keyframe(T, seq));
  ASSERT_TRUE(last.found) << last.status << "\n" << det.counts().summary();
  EXPECT_EQ(last.ref_seq, 0u);
  EXPECT_EQ(last.cur_seq, 100u);
  const Eigen::Isometry3d truth = s.poses[0].second.inverse() * s.poses[3].second;
  ASSERT_GT(truth.translation().norm(), 0.1);
  ASSERT_GT(Eigen::AngleAxisd(truth.linear()).angle() * 180 / M_PI, 5.0);
  const Eigen::Isometry3d err = truth.inverse() * last.T_ref_cur;
  EXPECT_LT(err.translation().norm(), 0.005) << err.translation().transpose();
  EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / M_PI, 0.2);
  EXPECT_GT(last.icp_inliers, 1000);
  EXPECT_GT(last.information.trace(), 0);
  EXPECT_EQ(det.counts().loops, 1);
  EXPECT_EQ(det.counts().keyframes, 4);
  // Keyframe 30 was scored for keyframe 100 too, 60 is closer than min_gap_frames;
  // whatever was verified is in the report.
  EXPECT_EQ(last.scored, 2);
  EXPECT_EQ(static_cast<int>(det.counts().events.size()), det.counts().verified);
  const Report r = loop_report(det.counts());
  EXPECT_NE(r.json.find("\"loops\": 1"), std::string::npos) << r.json;
}

TEST(LoopDetector, RefusesAViewOfTheSameMaterialsElsewhere) {
  const RoomVisits s;
  LoopDetector det(options());
  LoopResult last;
  for (const auto& [seq, T] : s.poses) last = det.add(keyframe(seq == 100 ? s.elsewhere : T, seq));
  EXPECT_FALSE(last.found) << last.status;
  EXPECT_EQ(det.counts().loops, 0);
  for (const auto& c : last.candidates) EXPECT_FALSE(c.refused.empty());
}

// Every earlier keyframe a candidate (no appearance score): the metric verification
// alone refuses them.
TEST(LoopDetector, VerificationRefusesWhatTheScoreLetThrough) {
  const RoomVisits s;
  LoopOptions o = options();
  o.min_score = 0;
  LoopDetector det(o);
  LoopResult last;
  for (const auto& [seq, T] : s.poses) last = det.add(keyframe(seq == 100 ? s.elsewhere : T, seq));
  EXPECT_FALSE(last.found) << last.status;
  ASSERT_EQ(last.candidates.size(), 2u);
  for (const auto& c : last.candidates) EXPECT_FALSE(c.reason.empty()) << c.ref_seq;
  int refused = 0;
  for (const auto& [why, n] : det.counts().refused) refused += n;
  EXPECT_EQ(refused, det.counts().verified);
}

TEST(LoopDetector, LeavesRecentKeyframesAlone) {
  const RoomVisits s;
  LoopOptions o = options();
  o.min_gap_frames = 101;  // keyframe 0 is too recent for keyframe 100
  LoopDetector det(o);
  LoopResult last;
  for (const auto& [seq, T] : s.poses) last = det.add(keyframe(T, seq));
  EXPECT_FALSE(last.found);
  EXPECT_EQ(last.scored, 0);
  EXPECT_EQ(last.status, "no candidate");
}

TEST(LoopDetector, RefusesTooFewRansacInliersWithTheReason) {
  const RoomVisits s;
  LoopOptions o = options();
  o.min_inliers = 100000;
  LoopDetector det(o);
  LoopResult last;
  for (const auto& [seq, T] : s.poses) last = det.add(keyframe(T, seq));
  EXPECT_FALSE(last.found);
  ASSERT_FALSE(last.candidates.empty());
  EXPECT_EQ(last.candidates[0].ref_seq, 0u);
  EXPECT_EQ(last.candidates[0].reason, "few inliers");
  EXPECT_GE(det.counts().refused.at("few inliers"), 1);
  EXPECT_NE(det.counts().summary().find("few inliers"), std::string::npos);
}

TEST(LoopDetector, SameResultOnEveryRun) {
  const RoomVisits s;
  std::vector<Features> kfs;
  for (const auto& [seq, T] : s.poses) kfs.push_back(keyframe(T, seq));
  LoopDetector a(options()), b(options());
  LoopResult ra, rb;
  for (const auto& f : kfs) ra = a.add(f);
  for (const auto& f : kfs) rb = b.add(f);
  ASSERT_TRUE(ra.found);
  EXPECT_EQ(ra.T_ref_cur.matrix(), rb.T_ref_cur.matrix());  // bit for bit
  EXPECT_EQ(ra.information, rb.information);
  EXPECT_EQ(a.counts().events, b.counts().events);
}

TEST(LoopDetector, KeyframeWithoutDepthIsCountedNotKept) {
  LoopDetector det(options());
  Features f;
  f.seq = 5;
  const LoopResult r = det.add(f);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.status, "keyframe without depth");
  EXPECT_EQ(det.counts().keyframes_without_depth, 1);
}

}  // namespace
}  // namespace rgbdflow::loop
