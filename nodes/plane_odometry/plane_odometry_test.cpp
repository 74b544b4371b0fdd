// The plane_odometry node through the real plugin (rgbdflow::Harness) on synthetic room
// frames; the planes are extracted as the planes node does (rgbdflow_planes). With SIFT
// points: tests/integration/wta.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_extraction.hpp"
#include "room_frames.hpp"

using rgbdflow::Harness;
using rgbdflow::test::camera_header;
using rgbdflow::test::room_frames;

TEST(PlaneOdometryNode, TracksRoomFramesAgainstGroundTruth) {
  const auto frames = room_frames(12, 2);
  Harness h("plane_odometry");
  for (std::size_t i = 0; i < frames.size(); ++i)
    h.push("planes", rgbdflow::planes::frame_planes(frames[i], {}), camera_header(i));  // as the planes node
  h.run();
  const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
  ASSERT_EQ(poses.size(), frames.size());
  const Eigen::Isometry3d T0 = *frames[0].T_world_camera_gt;
  int valid = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i]->valid) continue;
    ++valid;
    // Ground truth relative to the first camera (the odometry's world).
    const Eigen::Isometry3d gt = T0.inverse() * *frames[i].T_world_camera_gt;
    const Eigen::Isometry3d err = gt.inverse() * poses[i]->T_world_camera;
    EXPECT_LT(err.translation().norm(), 0.05) << "frame " << i;  // drift over a 0.6 m path
    EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / M_PI, 1.0) << "frame " << i;
  }
  EXPECT_GE(valid, 8);
  EXPECT_EQ(h.outputs<rgbdflow::RelativePose>("relative").size(), frames.size());
}

TEST(PlaneOdometryNode, GatedFramesAreNotTracked) {
  const auto frames = room_frames(3, 2);
  Harness h("plane_odometry");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    rgbdflow::Quality q;
    q.gated = i == 1;
    q.status = q.gated ? "test" : "";
    h.push("planes", rgbdflow::planes::frame_planes(frames[i], {}), camera_header(i));
    h.push("quality", q, camera_header(i));
  }
  h.run();
  const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_TRUE(poses[0]->valid);
  EXPECT_FALSE(poses[1]->valid);
  EXPECT_NE(poses[1]->status.find("gated"), std::string::npos);
}

TEST(PlaneOdometryNode, RelativePosesNameTheReferenceFrame) {
  // keyframe_every 2: frames 0, 2, 4 become the reference in turn.
  const auto frames = room_frames(5, 2);
  Harness h("plane_odometry", {{"keyframe_every", std::int64_t{2}}});
  for (std::size_t i = 0; i < frames.size(); ++i)
    h.push("planes", rgbdflow::planes::frame_planes(frames[i], {}), camera_header(i));
  h.run();
  const auto rel = h.outputs<rgbdflow::RelativePose>("relative");
  ASSERT_EQ(rel.size(), frames.size());
  const std::uint64_t ref[] = {0, 0, 0, 2, 2};
  for (std::size_t i = 0; i < rel.size(); ++i) {
    ASSERT_TRUE(rel[i]->valid) << i << ": " << rel[i]->status;
    EXPECT_EQ(rel[i]->cur_seq, i);
    EXPECT_EQ(rel[i]->ref_seq, ref[i]) << i;
    if (i > 0) {
      EXPECT_GE(rel[i]->inliers, 3) << i;
    }
  }
}
