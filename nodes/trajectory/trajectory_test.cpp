// The trajectory node through its plugin: eq. 11 composition of every frame in order,
// and the bracketing of frames between keyframes.
#include <gtest/gtest.h>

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

Eigen::Isometry3d pose(double rx, double ry, double rz, double tx, double ty, double tz) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(tx, ty, tz);
  return t;
}

TEST(TrajectoryNode, ComposesEq11AndEmitsEveryFrameInOrder) {
  Harness h("trajectory");
  h.set_align(AlignBy::kAny);
  // Depth world = SFM world scaled by 2 (identity rotation), keyframes 0 and 3.
  std::vector<Eigen::Isometry3d> gt;
  for (int i = 0; i < 6; ++i) {
    gt.push_back(pose(0, 0.05 * i, 0, 0.1 * i, 0, 0.02 * i));
    PoseStamped p;
    p.T_world_camera = gt.back();
    h.push("pose", p, header(static_cast<std::uint64_t>(i)));
  }
  TiePoints tp;
  tp.ref_seq = 0;
  tp.cur_seq = 3;
  tp.sfm_frame = "sfm/0";
  tp.T_sfm_cur = gt[3];
  tp.T_sfm_cur.translation() /= 2.0;
  tp.sfm_only = {{0, 0, 5}};
  h.push("tie_points", tp, header(3));
  Registration r;
  r.valid = true;
  r.scale = 2.0;
  h.push("registration", r, header(3));
  h.run();
  const auto out = h.outputs<PoseStamped>("pose");
  ASSERT_EQ(out.size(), 6u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(h.packets("pose")[i].header().seq, i);
    EXPECT_LT((out[i]->T_world_camera.matrix() - gt[i].matrix()).norm(), 1e-9) << i;
  }
  const auto final_poses = h.outputs<PoseStamped>("final_pose");  // at end of stream, every frame
  ASSERT_EQ(final_poses.size(), 6u);
  for (std::size_t i = 0; i < final_poses.size(); ++i)
    EXPECT_LT((final_poses[i]->T_world_camera.matrix() - gt[i].matrix()).norm(), 1e-9) << i;
  const auto far = h.outputs<PointCloud>("sfm_points");
  ASSERT_EQ(far.size(), 1u);
  ASSERT_EQ(far[0]->points.size(), 1u);
  EXPECT_NEAR(far[0]->points[0].z(), 10.0f, 1e-5f);
  // With the last pose's seq: a map that joins it by seq gets it in its last step.
  EXPECT_EQ(h.packets("sfm_points")[0].header().seq, 5u);
}

// The ICP poses slip by 1 cm per frame along x; the SFM keyframes 0 and 3 are exact.
// Streaming by eq. 11: between_keyframes: bracket (default) removes the slip on frames
// 1-2, forward keeps it.
TEST(TrajectoryNode, BracketsFramesBetweenKeyframes) {
  for (const std::string mode : {"bracket", "forward"}) {
    Harness h("trajectory", {{"between_keyframes", mode}, {"streaming", "eq11"}});
    h.set_align(AlignBy::kAny);
    std::vector<Eigen::Isometry3d> gt;
    for (int i = 0; i < 4; ++i) {
      gt.push_back(pose(0, 0.05 * i, 0, 0.1 * i, 0, 0.02 * i));
      PoseStamped p;
      p.T_world_camera = gt.back();
      p.T_world_camera.translation().x() -= 0.01 * i;
      p.stamp_s = 0.1 * i;
      h.push("pose", p, header(static_cast<std::uint64_t>(i)));
    }
    TiePoints tp;
    tp.ref_seq = 0;
    tp.cur_seq = 3;
    tp.sfm_frame = "sfm/0";
    tp.T_sfm_cur = gt[0].inverse() * gt[3];  // SFM frame = the first keyframe's camera, scale 1
    h.push("tie_points", tp, header(3));
    Registration r;
    r.valid = true;
    h.push("registration", r, header(3));
    h.run();
    const auto out = h.outputs<PoseStamped>("pose");
    ASSERT_EQ(out.size(), 4u) << mode;
    const double err2 = (out[2]->T_world_camera.translation() - gt[2].translation()).norm();
    if (mode == "bracket") {
      for (std::size_t i = 0; i < out.size(); ++i)
        EXPECT_LT((out[i]->T_world_camera.matrix() - gt[i].matrix()).norm(), 1e-9) << i;
      EXPECT_EQ(out[1]->status, "sfm:0-3");
    } else {
      EXPECT_NEAR(err2, 0.02, 1e-9);
      EXPECT_EQ(out[1]->status, "sfm:0");
    }
  }
}

// final_pose from the pose graph: the ICP slips 1 cm per frame along x, which its
// information (icp.relative) leaves unconstrained; SFM keyframes 0, 3, 6 are exact. The
// graph's colour edges take x from SFM; final: eq11 composes by eq. 11 instead.
TEST(TrajectoryNode, FinalPoseFromThePoseGraphUsesTheIcpInformation) {
  for (const std::string final_mode : {"pose_graph", "eq11"}) {
    Harness h("trajectory", {{"final", final_mode}});
    h.set_align(AlignBy::kAny);
    std::vector<Eigen::Isometry3d> gt;
    for (int i = 0; i <= 6; ++i) {
      gt.push_back(pose(0.03 * i, 0, 0, 0.1 * i, 0, 0.02 * i));  // turns about x: x stays the weak axis
      PoseStamped p;
      p.T_world_camera = gt.back();
      p.T_world_camera.translation().x() -= 0.01 * i;
      p.stamp_s = 0.1 * i;
      h.push("pose", p, header(static_cast<std::uint64_t>(i)));
      RelativePose rel;
      rel.ref_seq = i > 0 ? static_cast<std::uint64_t>(i - 1) : 0;
      rel.cur_seq = static_cast<std::uint64_t>(i);
      rel.inliers = 1000;
      rel.information = 1000 * Eigen::Matrix<double, 6, 6>::Identity();
      rel.information(3, 3) = 1e-3;
      h.push("relative", rel, header(static_cast<std::uint64_t>(i)));
    }
    for (int k : {3, 6}) {
      TiePoints tp;
      tp.ref_seq = static_cast<std::uint64_t>(k - 3);
      tp.cur_seq = static_cast<std::uint64_t>(k);
      tp.sfm_frame = "sfm/0";
      tp.T_sfm_cur = gt[0].inverse() * gt[static_cast<std::size_t>(k)];
      h.push("tie_points", tp, header(static_cast<std::uint64_t>(k)));
      Registration r;
      r.valid = true;
      h.push("registration", r, header(static_cast<std::uint64_t>(k)));
    }
    h.run();
    const auto out = h.outputs<PoseStamped>("final_pose");
    ASSERT_EQ(out.size(), 7u) << final_mode;
    for (std::size_t i = 0; i < out.size(); ++i)
      EXPECT_LT((out[i]->T_world_camera.translation() - gt[i].translation()).norm(), 2e-3)
          << final_mode << " " << i;
    EXPECT_EQ(out[4]->status, final_mode == "eq11" ? "sfm:3-6" : "graph:3-6");
  }
}

}  // namespace
}  // namespace rgbdflow
