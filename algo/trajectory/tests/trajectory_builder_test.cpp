// The trajectory stage on plain types: streams in any order -> eq. 11 poses of every
// frame, the depth cloud placed with them and the registered far SFM points.
#include "rgbdflow/trajectory/trajectory_builder.hpp"

#include <gtest/gtest.h>

namespace rgbdflow::mapping {
namespace {

Eigen::Isometry3d pose(int i) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.1 * i, 0, 0.02 * i);
  return t;
}

std::shared_ptr<const RgbdFrame> flat_frame(double z_m) {
  auto f = std::make_shared<RgbdFrame>();
  f->depth_camera = {8, 8, 10.0, 10.0, 3.5, 3.5};
  f->color_camera = f->depth_camera;
  f->depth = cv::Mat(8, 8, CV_32F, cv::Scalar(static_cast<float>(z_m)));
  f->color = cv::Mat(8, 8, CV_8UC3, cv::Scalar(30, 20, 10));  // BGR
  return f;
}

TEST(TrajectoryBuilder, ComposesEveryFrameOnceItsRegistrationArrives) {
  CloudOptions clouds;
  clouds.streaming_cloud = true;  // depth_points() before finish(): the streaming placement
  TrajectoryBuilder b({}, clouds);
  b.add_registration(3, [] {
    Registration r;
    r.valid = true;
    return r;
  }());
  for (int i = 0; i < 4; ++i) b.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, pose(i));
  b.add_frame(1, flat_frame(2.0));
  EXPECT_TRUE(b.take_ready(false).empty());  // no tie points yet: the registration waits
  EXPECT_EQ(b.pending_registrations(), 1u);
  TiePoints t;
  t.ref_seq = 0;
  t.cur_seq = 3;
  t.sfm_frame = "sfm/0";
  t.T_sfm_cur = pose(0).inverse() * pose(3);  // SFM frame = the first keyframe's camera, scale 1
  t.sfm_only = {{0, 0, 5}};
  b.add_tie_points(3, t);
  const auto out = b.take_ready(false);
  EXPECT_EQ(b.pending_registrations(), 0u);
  ASSERT_EQ(out.size(), 4u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].seq, i);
    EXPECT_LT((out[i].T_world_camera.matrix() - pose(static_cast<int>(i)).matrix()).norm(), 1e-9) << i;
  }
  const auto all = b.recompose_all();
  ASSERT_EQ(all.size(), 4u);
  // Frame 1's depth (2 m, every 4th pixel) placed with its pose, coloured RGB.
  const PointCloud depth = b.depth_points();
  ASSERT_EQ(depth.points.size(), 4u);
  ASSERT_EQ(depth.colors.size(), 4u);
  EXPECT_EQ(depth.colors[0], (std::array<std::uint8_t, 3>{10, 20, 30}));
  for (const auto& p : depth.points) EXPECT_NEAR((pose(1).inverse() * p.cast<double>()).z(), 2.0, 1e-5);
  // A frame arriving after its pose left is placed too.
  b.add_frame(2, flat_frame(3.0));
  EXPECT_EQ(b.depth_points().points.size(), 8u);
  // The far SFM point, registered: the first keyframe's camera is the SFM frame.
  const PointCloud far = b.sfm_points();
  ASSERT_EQ(far.points.size(), 1u);
  EXPECT_LT((far.points[0].cast<double>() - pose(0) * Eigen::Vector3d(0, 0, 5)).norm(), 1e-5);
}

TEST(TrajectoryBuilder, PoseGraphDepthCloudIsTheSubmapsAtTheFinalPoses) {
  // Defaults: the pose-graph final trajectory, no streaming cloud kept. Blocks of two
  // frames: by frame 6 the blocks of frames 0-1 and 2-3 are kept as voxel means; frame 1
  // arrives after every pose has left, so it goes to its kept block beside the means.
  TrajectoryOptions o;
  o.mode = TrajectoryOptions::Mode::kIcp;
  o.graph_keyframe_frames = 2;
  TrajectoryBuilder b(o, {});
  const auto depth_of = [](int i) { return 2.0 + 0.25 * i; };
  for (int i = 0; i < 8; ++i) {
    b.add_depth_pose(static_cast<std::uint64_t>(i), 0.1 * i, pose(i));
    if (i != 1) b.add_frame(static_cast<std::uint64_t>(i), flat_frame(depth_of(i)));
  }
  ASSERT_EQ(b.take_ready(true).size(), 8u);
  b.add_frame(1, flat_frame(depth_of(1)));
  EXPECT_TRUE(b.depth_points().points.empty());  // nothing placed at the streaming poses
  EXPECT_EQ(b.submaps(), 4u);
  ASSERT_EQ(b.finish().size(), 8u);
  const PointCloud depth = b.depth_points();
  ASSERT_EQ(depth.points.size(), 32u);  // 8 frames x 4 pixels, each its own voxel
  // Every frame's four points, each on that frame's plane seen from its pose.
  std::vector<int> on(8, 0);
  for (const auto& p : depth.points)
    for (int i = 0; i < 8; ++i)
      if (std::abs((pose(i).inverse() * p.cast<double>()).z() - depth_of(i)) < 1e-5) ++on[i];
  for (int i = 0; i < 8; ++i) EXPECT_EQ(on[i], 4) << "frame " << i;
}

}  // namespace
}  // namespace rgbdflow::mapping
