// The gt_pose node through its plugin: the frame's ground truth, or invalid without one.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

TEST(GtPoseNode, GroundTruthOfEachFrameOrInvalid) {
  Harness h("gt_pose");
  RgbdFrame with;
  with.stamp_s = 1.5;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  with.T_world_camera_gt = T;
  RgbdFrame without;
  without.stamp_s = 1.6;
  Header a, b;
  a.seq = 0;
  b.seq = 1;
  h.push("frame", with, a);
  h.push("frame", without, b);
  h.run();
  const auto poses = h.outputs<PoseStamped>("pose");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[0]->valid);
  EXPECT_DOUBLE_EQ(poses[0]->stamp_s, 1.5);
  EXPECT_TRUE(poses[0]->T_world_camera.isApprox(T));
  EXPECT_FALSE(poses[1]->valid);
  EXPECT_EQ(poses[1]->status, "no ground truth");
  EXPECT_DOUBLE_EQ(poses[1]->stamp_s, 1.6);
}

}  // namespace
}  // namespace rgbdflow
