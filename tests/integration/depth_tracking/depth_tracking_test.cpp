// Depth tracking of the synthetic corridor: frames of the synthetic_rgbd plugin tracked
// by the icp plugin (two real plugins through rgbdflow::Harness).
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

// The synth helper's renderer through its own plugin: corridor frames, depth <= 3 m.
TEST(IcpNode, FollowsTheSyntheticCorridor) {
  Harness cam("synthetic_rgbd",
              {{"scene", std::string("corridor")}, {"depth_max_m", 3.0}, {"seed", std::int64_t{7}}});
  cam.run(8);
  const auto frames = cam.outputs<RgbdFrame>("frame");
  ASSERT_GE(frames.size(), 6u);
  // Frame-to-keyframe: along the corridor point-to-plane is degenerate and the young
  // model (reference: model) of the first frames slips by 1.5-2.5 cm here (measured).
  Harness icp("icp", {{"anchor", std::string("ground_truth")}, {"reference", std::string("keyframe")}});
  for (std::size_t i = 0; i < frames.size(); ++i)
    icp.push("frame", frames[i], cam.packets("frame")[i].header());
  icp.run();
  const auto poses = icp.outputs<PoseStamped>("pose");
  ASSERT_EQ(poses.size(), frames.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_TRUE(poses[i]->valid) << poses[i]->status;
    EXPECT_LT((poses[i]->T_world_camera.translation() - frames[i]->T_world_camera_gt->translation()).norm(),
              0.01)
        << "frame " << i;
  }
}

}  // namespace
}  // namespace rgbdflow
