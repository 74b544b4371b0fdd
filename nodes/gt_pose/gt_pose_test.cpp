// gt_pose through its real plugin (rgbdflow::Harness).
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;

TEST(GtPoseNode, GroundTruthOrInvalid) {
  Harness h("gt_pose");
  rgbdflow::RgbdFrame f;
  f.stamp_s = 3.5;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  f.T_world_camera_gt = T;
  rgbdflow::Header hd;
  hd.seq = 0;
  h.push("frame", f, hd);
  f.T_world_camera_gt.reset();
  hd.seq = 1;
  h.push("frame", f, hd);
  h.run();
  const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[0]->valid);
  EXPECT_EQ(poses[0]->T_world_camera.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(poses[0]->stamp_s, 3.5);
  EXPECT_FALSE(poses[1]->valid);
}

}  // namespace
