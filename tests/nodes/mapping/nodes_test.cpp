// The icp node through its real plugin (Harness).
#include <gtest/gtest.h>

#include "box_scene.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

Header header(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'333'333;
  h.frame_id = "camera";
  return h;
}

RgbdFrame box_frame(const Eigen::Isometry3d& T_world_camera, std::uint64_t index) {
  const auto k = mapping::test::vga();
  RgbdFrame f;
  f.depth = mapping::test::render_depth(mapping::test::BoxScene{}, T_world_camera, k);
  f.color = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(90, 120, 150));
  f.depth_camera = {k.width, k.height, k.fx, k.fy, k.cx, k.cy};
  f.color_camera = f.depth_camera;
  f.T_world_camera_gt = T_world_camera;
  f.stamp_s = 0.033 * static_cast<double>(index);
  f.index = index;
  return f;
}

TEST(IcpNode, TrajectoryFollowsKnownMotionAnchoredAtGroundTruth) {
  Harness h("icp", {{"anchor", std::string("ground_truth")}});
  std::vector<Eigen::Isometry3d> gt;
  for (int i = 0; i < 4; ++i) {
    gt.push_back(mapping::test::pose(0.01 * i, 0.02 * i, 0, 0.02 * i, 0, 0.03 * i + 0.1));
    h.push("frame", box_frame(gt.back(), static_cast<std::uint64_t>(i)),
           header(static_cast<std::uint64_t>(i)));
  }
  h.run();
  const auto poses = h.outputs<PoseStamped>("pose");
  const auto rel = h.outputs<RelativePose>("relative");
  ASSERT_EQ(poses.size(), 4u);
  ASSERT_EQ(rel.size(), 4u);
  EXPECT_FALSE(rel[0]->valid);  // first frame
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(poses[static_cast<std::size_t>(i)]->valid) << poses[static_cast<std::size_t>(i)]->status;
    EXPECT_LT((poses[static_cast<std::size_t>(i)]->T_world_camera.translation() -
               gt[static_cast<std::size_t>(i)].translation())
                  .norm(),
              2e-3);
  }
  EXPECT_TRUE(rel[3]->valid);
  EXPECT_FALSE(rel[3]->up_to_scale);
  EXPECT_EQ(rel[3]->ref_seq, 2u);
  const Eigen::Isometry3d truth = gt[2].inverse() * gt[3];
  EXPECT_LT((rel[3]->T_ref_cur.translation() - truth.translation()).norm(), 1e-3);
}

}  // namespace
}  // namespace rgbdflow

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
