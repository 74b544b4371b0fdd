// MapFusion on plain types: pose source and counted frames without a pose, the frame
// stride, gating, points in the camera frame, the far-field policy, snapshot / update
// cadence, and the files of the finished map (an empty map writes no preview and is an
// error).
#include "rgbdflow/tsdf/map_fusion.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "analytic_scene.hpp"

namespace rgbdflow::vdb {
namespace {

namespace fs = std::filesystem;

// A wall 1 m in front of a camera at the origin looking along +z.
RgbdFrame wall_frame(double z_m = 1.0) {
  const PinholeCamera K = test::test_camera(160, 120);
  test::Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), z_m});
  RgbdFrame f;
  f.depth_camera = f.color_camera = K;
  f.depth = scene.render(K, Eigen::Isometry3d::Identity());
  f.color = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(30, 160, 60));
  f.T_world_camera_gt = Eigen::Isometry3d::Identity();
  return f;
}

TsdfOptions coarse() {
  TsdfOptions o;
  o.voxel_m = 0.02;
  o.truncation_m = 0.06;
  return o;
}

TEST(MapFusion, FramesWithoutAValidPoseAreCountedNotFused) {
  MapFusion fusion(coarse(), MapFusionOptions{});  // pose source: input
  const RgbdFrame f = wall_frame();
  PoseStamped lost;
  lost.valid = false;
  lost.status = "lost";
  const PoseStamped good;
  EXPECT_EQ(fusion.step({0, &f, nullptr}).warnings.size(), 1u);  // no pose: the ground truth is not used
  const StepResult r = fusion.step({1, &f, &lost});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("frame 1: no pose (invalid: lost)"), std::string::npos) << r.warnings[0];
  EXPECT_TRUE(fusion.step({2, &f, &good}).warnings.empty());
  EXPECT_EQ(fusion.frames_in(), 3);
  EXPECT_EQ(fusion.frames_without_pose(), 2);
  EXPECT_EQ(fusion.volume().stats().frames_integrated, 1);
  const FinishResult end = fusion.finish(0.0);
  ASSERT_EQ(end.warnings.size(), 1u);
  EXPECT_EQ(end.warnings[0], "2 of 3 frames had no pose and were not fused");
  EXPECT_EQ(end.map->frames_skipped, 2);
  EXPECT_EQ(end.map->frames_integrated, 1);
  EXPECT_GT(end.mesh->triangles.size(), 100u);
  EXPECT_EQ(fusion.empty_map_error(), "");
}

TEST(MapFusion, FrameStrideFusesTheDepthOfEveryNthFrameAndKeepsThePosesOfTheOthers) {
  MapFusionOptions o;
  o.frame_stride = 3;
  MapFusion fusion(coarse(), o);
  const RgbdFrame f = wall_frame();
  const PoseStamped good;
  for (std::uint64_t seq = 0; seq < 7; ++seq) EXPECT_TRUE(fusion.step({seq, &f, &good}).warnings.empty());
  EXPECT_EQ(fusion.volume().stats().frames_integrated, 3);  // seq 0, 3 and 6
  EXPECT_EQ(fusion.frames_without_pose(), 0);
}

TEST(MapFusion, GroundTruthPoseSourceAndGatedFrames) {
  MapFusionOptions o;
  o.pose_source = PoseSource::kGroundTruth;
  MapFusion fusion(coarse(), o);
  const RgbdFrame f = wall_frame();
  Quality gated;
  gated.gated = true;
  // A gated step skips its points too.
  PointCloud pts;
  pts.frame = "world";
  pts.points = {Eigen::Vector3f(0, 0, 2.0f)};
  EXPECT_TRUE(fusion.step({0, &f, nullptr, &gated, &pts}).warnings.empty());
  EXPECT_EQ(fusion.frames_gated(), 1);
  EXPECT_EQ(fusion.volume().stats().frames_integrated, 0);
  EXPECT_EQ(fusion.volume().stats().points_integrated, 0);
  fusion.step({1, &f});
  EXPECT_EQ(fusion.volume().stats().frames_integrated, 1);
  const auto d = fusion.volume().tsdf_at(Eigen::Vector3d(0, 0, 1.0));
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 0.0, 0.005);
}

TEST(MapFusion, CameraFramePointsArePlacedByTheLastPose) {
  MapFusion fusion(coarse(), MapFusionOptions{});
  PoseStamped p;
  p.T_world_camera.translation() = Eigen::Vector3d(0.5, 0, 0);
  const RgbdFrame f = wall_frame();
  fusion.step({0, &f, &p});
  PointCloud pts;
  pts.frame = "camera";
  pts.points = {Eigen::Vector3f(0, 0, 6.0f)};  // beyond the depth range
  fusion.step({1, nullptr, nullptr, nullptr, &pts});
  EXPECT_EQ(fusion.volume().stats().points_integrated, 1);
  EXPECT_GT(fusion.volume().weight_at(Eigen::Vector3d(0.5, 0, 6.0)), 0.0f);
  EXPECT_EQ(fusion.volume().weight_at(Eigen::Vector3d(0.0, 0, 6.0)), 0.0f);
}

TEST(MapFusion, FarFieldInsideTheSensorRangeIsNotFused) {
  MapFusionOptions o;
  o.pose_source = PoseSource::kGroundTruth;
  MapFusion fusion(coarse(), o);  // sensor range: depth_max_m 4 m
  StereoDepth s;
  s.camera = test::test_camera(80, 60);
  s.depth = cv::Mat(60, 80, CV_32F, cv::Scalar(2.0f));
  s.sigma_m = cv::Mat(60, 80, CV_32F, cv::Scalar(0.05f));
  s.ref_seq = 7;
  const StepResult r = fusion.step({0, nullptr, nullptr, nullptr, nullptr, &s});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].rfind("stereo depth of keyframe 7: ", 0), 0u) << r.warnings[0];
  s.depth.setTo(6.0f);
  EXPECT_TRUE(fusion.step({1, nullptr, nullptr, nullptr, nullptr, &s}).warnings.empty());
  EXPECT_EQ(fusion.volume().stats().far_field_integrated, 1);
}

TEST(MapFusion, SnapshotsAndUpdatesAtTheirCadence) {
  MapFusionOptions o;
  o.pose_source = PoseSource::kGroundTruth;
  o.map_every = 3;
  o.update_every = 2;
  MapFusion fusion(coarse(), o);
  const RgbdFrame f = wall_frame();
  std::vector<int> maps, updates;
  for (int i = 1; i <= 6; ++i) {
    const StepResult r = fusion.step({static_cast<std::uint64_t>(i), &f});
    if (r.map) maps.push_back(i);
    if (r.update) updates.push_back(i);
  }
  EXPECT_EQ(maps, (std::vector<int>{3, 6}));
  EXPECT_EQ(updates, (std::vector<int>{2, 4, 6}));
  const FinishResult end = fusion.finish(0.0);
  EXPECT_FALSE(end.update);  // nothing changed since step 6
  EXPECT_EQ(end.map->frames_integrated, 6);
  EXPECT_EQ(end.map->volume.get(), &fusion.volume());  // the final map shares the volume
}

TEST(MapFusion, FilesOfAMapAndOfAnEmptyMap) {
  const fs::path dir = fs::temp_directory_path() / ("rgbdflow_map_fusion_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto resolve = [&dir](const std::string& p) { return (dir / p).string(); };
  MapFileOptions files;
  files.preview_width = 64;
  files.preview_height = 48;
  MapFusionOptions o;
  o.pose_source = PoseSource::kGroundTruth;
  {
    MapFusion fusion(coarse(), o);
    const RgbdFrame f = wall_frame();
    fusion.step({0, &f});
    const FinishResult end = fusion.finish(0.0);
    EXPECT_EQ(fusion.write_files(files, *end.mesh, resolve), "");
    EXPECT_TRUE(fs::exists(dir / "map.vdb"));
    EXPECT_TRUE(fs::exists(dir / "mesh.ply"));
    EXPECT_TRUE(fs::exists(dir / "preview.png"));
    files.preview_pose = {0, 0, 0};
    EXPECT_NE(fusion.write_files(files, *end.mesh, resolve).find("preview_pose: expected 0 or 7"),
              std::string::npos);
    files.preview_pose.clear();
  }
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    MapFusion fusion(coarse(), o);
    RgbdFrame f = wall_frame();
    f.T_world_camera_gt.reset();
    fusion.step({0, &f});
    const FinishResult end = fusion.finish(0.0);
    EXPECT_EQ(fusion.write_files(files, *end.mesh, resolve), "");
    EXPECT_TRUE(fs::exists(dir / "map.vdb"));
    EXPECT_FALSE(fs::exists(dir / "preview.png"));
    EXPECT_EQ(fusion.empty_map_error(),
              "the map is empty: none of 1 frames was fused (1 without a pose, 0 gated)");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rgbdflow::vdb
