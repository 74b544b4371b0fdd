// MapFusion on plain types: pose source and counted frames without a pose, the frame
// stride, gating, points in the camera frame, the far-field policy, snapshot / update
// cadence, and the files of the finished map (an empty map writes no preview and is an
// error).
#include "rgbdflow/tsdf/map_fusion.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <limits>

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

// Re-integration: a frame fused at a wrong streaming pose (0.25 m too far along z) is
// fused again at its final pose at end of stream; the map then holds one wall where the
// final poses put it, and none where the streaming pose did.
struct WallCount {
  std::size_t at_1_00 = 0, at_1_25 = 0, elsewhere = 0;
};
WallCount mesh_walls(const TriangleMesh& m) {
  WallCount c;
  for (const auto& v : m.vertices) {
    if (std::abs(v.z() - 1.0f) < 0.01f) {
      ++c.at_1_00;
    } else if (std::abs(v.z() - 1.25f) < 0.01f) {
      ++c.at_1_25;
    } else {
      ++c.elsewhere;
    }
  }
  return c;
}

TEST(MapFusion, ReintegrationMovesAFrameFromItsStreamingPoseToItsFinalPose) {
  const RgbdFrame f = wall_frame();  // the wall 1 m in front of the camera
  PoseStamped right, wrong;
  wrong.T_world_camera.translation() = Eigen::Vector3d(0, 0, 0.25);
  for (const Reintegrate mode : {Reintegrate::kOff, Reintegrate::kFinal}) {
    MapFusionOptions o;
    o.reintegrate = mode;
    MapFusion fusion(coarse(), o);
    EXPECT_TRUE(fusion.step({0, &f, &wrong}).warnings.empty());  // streaming: the wall at z = 1.25
    FusionStep fin;
    fin.seq = 0;
    fin.final_pose = &right;  // final: the wall at z = 1
    EXPECT_TRUE(fusion.step(fin).warnings.empty());
    const FinishResult end = fusion.finish(0.0);
    if (mode == Reintegrate::kOff) {  // the final pose is counted, not used
      ASSERT_EQ(end.warnings.size(), 1u);
      EXPECT_EQ(end.warnings[0].rfind("1 final poses arrived and were not used (reintegrate: off)", 0), 0u);
    } else {
      EXPECT_TRUE(end.warnings.empty()) << end.warnings[0];
    }
    const WallCount c = mesh_walls(*end.mesh);
    const std::optional<float> at_final = fusion.volume().tsdf_at(Eigen::Vector3d(0.05, -0.03, 1.0));
    const std::optional<float> at_streaming = fusion.volume().tsdf_at(Eigen::Vector3d(0.05, -0.03, 1.25));
    if (mode == Reintegrate::kOff) {
      EXPECT_GT(c.at_1_25, 100u);
      EXPECT_EQ(c.at_1_00, 0u);
      EXPECT_EQ(end.map->frames_reintegrated, 0);
      ASSERT_TRUE(at_streaming.has_value());
      EXPECT_NEAR(*at_streaming, 0.0, 0.002);
    } else {
      EXPECT_GT(c.at_1_00, 100u);
      EXPECT_EQ(c.at_1_25, 0u);
      EXPECT_EQ(c.elsewhere, 0u);
      ASSERT_TRUE(at_final.has_value());
      EXPECT_NEAR(*at_final, 0.0, 0.002);  // the zero crossing where the final pose puts the wall
      EXPECT_FALSE(at_streaming.has_value() && std::abs(*at_streaming) < 0.05f);
      EXPECT_EQ(end.map->frames_reintegrated, 1);
      EXPECT_GT(end.map->store_bytes, 0);
      EXPECT_EQ(fusion.frames_reintegrated(), 1);
    }
  }
}

// The same frames at the same poses: the re-integrated map equals the streaming one up to
// the store's 0.2 mm depth step, also in winner-take-all mode (each frame keeps its score,
// so the best observation wins again).
TEST(MapFusion, ReintegrationAtTheStreamingPosesKeepsTheMapAndTheWtaWinners) {
  TsdfOptions t = coarse();
  t.mode = FusionMode::kWta;
  const RgbdFrame near = wall_frame(1.0), far = wall_frame(1.1);
  Quality good, poor;
  good.score = 10;
  poor.score = 1;
  const PoseStamped p;
  MapFusionOptions off, on;
  on.reintegrate = Reintegrate::kFinal;
  MapFusion streaming(t, off), again(t, on);
  for (MapFusion* m : {&streaming, &again}) {
    m->step({0, &near, &p, &good});
    m->step({1, &far, &p, &poor});  // discarded where the near wall's voxels won
    FusionStep a, b;
    a.seq = 0;
    b.seq = 1;
    a.final_pose = b.final_pose = &p;
    m->step(a);
    m->step(b);
    m->finish(0.0);
  }
  EXPECT_EQ(again.frames_reintegrated(), 2);
  int compared = 0;
  for (double z = 0.9; z <= 1.2; z += 0.01)
    for (double x = -0.1; x <= 0.1; x += 0.05) {
      const Eigen::Vector3d q(x, 0.02, z);
      const auto a = streaming.volume().tsdf_at(q), b = again.volume().tsdf_at(q);
      ASSERT_EQ(a.has_value(), b.has_value()) << q.transpose();
      if (!a) continue;
      EXPECT_NEAR(*a, *b, 2e-4) << q.transpose();
      ++compared;
    }
  EXPECT_GT(compared, 50);
  const auto wall = again.volume().tsdf_at(Eigen::Vector3d(0, 0.02, 1.0));
  ASSERT_TRUE(wall.has_value());
  EXPECT_NEAR(*wall, 0.0, 0.003);  // the near (better) wall won
}

TEST(MapFusion, FramesOverTheBudgetAreCountedAndTheStreamingMapIsKept) {
  const RgbdFrame f = wall_frame();
  PoseStamped wrong, right;
  wrong.T_world_camera.translation() = Eigen::Vector3d(0, 0, 0.25);
  FrameStore probe(FrameStoreOptions{});
  DepthObservation obs{f.depth, f.depth_camera, f.color, f.color_camera, f.T_color_depth, {}, std::nullopt};
  ASSERT_TRUE(probe.add(0, obs));
  MapFusionOptions o;
  o.reintegrate = Reintegrate::kFinal;
  o.reintegrate_budget_mb = 2.5 * static_cast<double>(probe.bytes()) / (1024.0 * 1024.0);  // two frames fit
  MapFusion fusion(coarse(), o);
  std::vector<std::string> warnings;
  for (std::uint64_t seq = 0; seq < 5; ++seq) {
    const StepResult r = fusion.step({seq, &f, &wrong});
    warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
  }
  ASSERT_EQ(warnings.size(), 1u);  // once, at the first frame that did not fit
  EXPECT_EQ(warnings[0].rfind("frame 2: the kept frames exceed reintegrate_budget_mb", 0), 0u) << warnings[0];
  EXPECT_EQ(fusion.store().refused(), 3);   // frames 2, 3, 4
  EXPECT_EQ(fusion.store().released(), 2);  // 0 and 1, let go
  EXPECT_EQ(fusion.store().size(), 0u);
  EXPECT_EQ(fusion.store().bytes(), 0);
  for (std::uint64_t seq = 0; seq < 5; ++seq) {
    FusionStep s;
    s.seq = seq;
    s.final_pose = &right;
    fusion.step(s);
  }
  const FinishResult end = fusion.finish(0.0);
  ASSERT_EQ(end.warnings.size(), 1u);
  EXPECT_EQ(end.warnings[0].rfind("re-integration did not run: 5 fused frames took more than "
                                  "reintegrate_budget_mb",
                                  0),
            0u)
      << end.warnings[0];
  EXPECT_NE(end.warnings[0].find("the map is the streaming one"), std::string::npos);
  EXPECT_EQ(end.map->frames_reintegrated, 0);
  EXPECT_EQ(end.map->frames_integrated, 5);  // the streaming map, whole
  EXPECT_GT(mesh_walls(*end.mesh).at_1_25, 100u);
}

TEST(MapFusion, FramesWithoutAFinalPoseAreCountedAndWithNoneTheStreamingMapIsKept) {
  const RgbdFrame f = wall_frame();
  const PoseStamped p;
  MapFusionOptions o;
  o.reintegrate = Reintegrate::kFinal;
  {
    MapFusion fusion(coarse(), o);
    fusion.step({0, &f, &p});
    fusion.step({1, &f, &p});
    const FinishResult end = fusion.finish(0.0);
    ASSERT_EQ(end.warnings.size(), 1u);
    EXPECT_EQ(
        end.warnings[0].rfind("re-integration did not run: no final pose arrived for the 2 kept frames", 0),
        0u)
        << end.warnings[0];
    EXPECT_EQ(end.map->frames_integrated, 2);
  }
  {
    MapFusion fusion(coarse(), o);
    fusion.step({0, &f, &p});
    fusion.step({1, &f, &p});
    FusionStep s;
    s.seq = 1;
    s.final_pose = &p;
    fusion.step(s);
    const FinishResult end = fusion.finish(0.0);
    ASSERT_EQ(end.warnings.size(), 1u);
    EXPECT_EQ(end.warnings[0],
              "1 of the 2 kept frames had no final pose (first: frame 0): not in the re-integrated map");
    EXPECT_EQ(fusion.frames_without_final_pose(), 1);
    EXPECT_EQ(end.map->frames_integrated, 1);
    EXPECT_EQ(end.map->frames_reintegrated, 1);
  }
  {  // final poses only for frames that were not kept: the streaming map, not an empty one
    MapFusion fusion(coarse(), o);
    fusion.step({0, &f, &p});
    FusionStep s;
    s.seq = 7;
    s.final_pose = &p;
    fusion.step(s);
    const FinishResult end = fusion.finish(0.0);
    ASSERT_EQ(end.warnings.size(), 1u);
    EXPECT_EQ(
        end.warnings[0].rfind("re-integration did not run: none of the 1 kept frames has a final pose", 0),
        0u)
        << end.warnings[0];
    EXPECT_EQ(end.map->frames_integrated, 1);
    EXPECT_EQ(fusion.empty_map_error(), "");
  }
}

// Far-field depth is kept too and fused again after the frames, at its keyframe's pose
// moved by that keyframe's correction (final * streaming^-1).
TEST(MapFusion, ReintegrationMovesFarFieldDepthWithItsKeyframe) {
  const RgbdFrame f = wall_frame();
  PoseStamped right, wrong;
  wrong.T_world_camera.translation() = Eigen::Vector3d(0, 0, 0.25);
  MapFusionOptions o;
  o.reintegrate = Reintegrate::kFinal;
  MapFusion fusion(coarse(), o);  // sensor range: depth_max_m 4 m
  fusion.step({3, &f, &wrong});
  StereoDepth st;
  st.camera = test::test_camera(320, 240);  // rays 4 px apart (alloc_stride_px) within a leaf at 6 m
  st.depth = cv::Mat(240, 320, CV_32F, cv::Scalar(6.0f));
  st.sigma_m = cv::Mat(240, 320, CV_32F, cv::Scalar(0.05f));
  st.ref_seq = 3;
  st.T_world_camera = wrong.T_world_camera;  // the keyframe's streaming pose
  EXPECT_TRUE(fusion.step({4, nullptr, nullptr, nullptr, nullptr, &st}).warnings.empty());
  EXPECT_GT(fusion.volume().weight_at(Eigen::Vector3d(0, 0, 6.25)), 0.0f);
  FusionStep fin;
  fin.seq = 3;
  fin.final_pose = &right;
  fusion.step(fin);
  const FinishResult end = fusion.finish(0.0);
  EXPECT_TRUE(end.warnings.empty()) << end.warnings[0];
  EXPECT_EQ(fusion.volume().stats().far_field_integrated, 1);
  EXPECT_GT(fusion.volume().weight_at(Eigen::Vector3d(0, 0, 6.0)), 0.0f);
  EXPECT_EQ(fusion.volume().weight_at(Eigen::Vector3d(0, 0, 6.25)), 0.0f);
  EXPECT_GT(fusion.store().bytes(), 320 * 240 * 8);
}

TEST(FrameStore, DepthKeepsItsFifthOfAMillimetreAndColourItsPixels) {
  RgbdFrame f = wall_frame(1.23456);
  f.depth.at<float>(3, 4) = std::numeric_limits<float>::quiet_NaN();
  f.depth.at<float>(5, 6) = 20.0f;  // beyond what the store holds: missing
  cv::randu(f.color, cv::Scalar::all(0), cv::Scalar::all(255));
  const DepthObservation obs{f.depth, f.depth_camera, f.color, f.color_camera, f.T_color_depth, {}, 3.5};
  for (const DepthStorage d :
       {DepthStorage::kZstd, DepthStorage::kJpegLs, DepthStorage::kPng, DepthStorage::kRaw})
    for (const ColorStorage c :
         {ColorStorage::kRaw, ColorStorage::kPng, ColorStorage::kJpeg, ColorStorage::kNone}) {
      FrameStoreOptions so;
      so.depth = d;
      so.color = c;
      FrameStore store(so);
      ASSERT_TRUE(store.add(9, obs));
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(1, 2, 3);
      const DepthObservation back = store.observation(0, T);
      EXPECT_EQ(store.seq(0), 9u);
      EXPECT_TRUE(back.T_world_camera.isApprox(T));
      ASSERT_TRUE(back.score.has_value());
      EXPECT_EQ(*back.score, 3.5);
      EXPECT_EQ(back.depth.at<float>(3, 4), 0.0f);
      EXPECT_EQ(back.depth.at<float>(5, 6), 0.0f);
      double max_err = 0;
      for (int v = 10; v < f.depth.rows; ++v)
        for (int u = 10; u < f.depth.cols; ++u)
          max_err = std::max(max_err, std::abs(double(back.depth.at<float>(v, u)) - f.depth.at<float>(v, u)));
      EXPECT_LE(max_err, 0.5 * kStoreDepthUnitM + 1e-6);
      if (c == ColorStorage::kNone) {
        EXPECT_TRUE(back.color.empty());
      } else if (c == ColorStorage::kJpeg) {
        EXPECT_EQ(back.color.size(), f.color.size());
      } else {
        EXPECT_EQ(cv::norm(back.color, f.color, cv::NORM_INF), 0.0);
      }
    }
}

}  // namespace
}  // namespace rgbdflow::vdb
