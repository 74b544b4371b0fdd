// Node tests of vdb_fusion through its real plugin (rgbdflow::Harness): outputs,
// files written in flush, skipped / gated frames counted, map updates, and far-field
// (stereo) fusion that leaves the sensor's range to the sensor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "analytic_scene.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow {
namespace {

namespace fs = std::filesystem;
using vdb::test::look_at;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("rgbdflow_vdb_node_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path);
  }
  ~TempDir() {
    if (!std::getenv("RGBDFLOW_KEEP_TEST_OUTPUT")) fs::remove_all(path);
  }
};

RgbdFrame make_frame(const vdb::test::Scene& scene, const Eigen::Isometry3d& T, std::uint64_t index) {
  const PinholeCamera K = vdb::test::test_camera(320, 240);
  RgbdFrame f;
  f.depth_camera = K;
  f.color_camera = f.depth_camera;
  f.depth = scene.render(K, T);
  f.color = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(30, 160, 60));
  f.T_world_camera_gt = T;
  f.index = index;
  f.stamp_s = static_cast<double>(index) / 30.0;
  return f;
}

vdb::test::Scene box_on_floor() {
  vdb::test::Scene s;
  s.planes.push_back({Eigen::Vector3d(0, 0, 1), 0.0});
  s.boxes.push_back({Eigen::Vector3d(-0.2, -0.2, 0.0), Eigen::Vector3d(0.2, 0.2, 0.3)});
  return s;
}

Header hdr(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'333'333;
  return h;
}

// Frames 0..n-1 of the box on the floor, seen from an orbit at 1.2 m (seq = frame).
void push_orbit(Harness& h, int n) {
  const auto scene = box_on_floor();
  for (int i = 0; i < n; ++i) {
    const double a = 0.4 * i;
    const auto seq = static_cast<std::uint64_t>(i);
    h.push("frame",
           make_frame(scene,
                      look_at(Eigen::Vector3d(1.2 * std::cos(a), 1.2 * std::sin(a), 0.9),
                              Eigen::Vector3d(0, 0, 0.1)),
                      seq),
           hdr(seq));
  }
}

TEST(VdbFusionNode, FusesFramesAndWritesVdbMeshPreview) {
  TempDir dir;
  Harness h("vdb_fusion",
            {{"pose_source", std::string("ground_truth")},
             {"voxel_m", 0.02},
             {"truncation_m", 0.06},
             {"update_every", std::int64_t{1}},
             {"preview_width", std::int64_t{160}},
             {"preview_height", std::int64_t{120}}},
            dir.path.string());
  push_orbit(h, 4);
  h.run();
  EXPECT_TRUE(h.warnings().empty());
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);  // map_every 0: only the final map
  const TsdfMap& m = *maps.back();
  EXPECT_EQ(m.frames_integrated, 4);
  EXPECT_EQ(m.frames_skipped, 0);
  EXPECT_EQ(m.mode, "weighted");
  EXPECT_GT(m.active_voxels, 1000);
  ASSERT_TRUE(m.volume);
  EXPECT_EQ(m.volume->stats().active_voxels, m.active_voxels);
  // the box top is at z = 0.3: the map reads ~0 there
  const auto d = m.volume->tsdf_at(Eigen::Vector3d(0.0, 0.0, 0.3));
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 0.0, 0.005);

  const auto meshes = h.outputs<TriangleMesh>("mesh");
  ASSERT_EQ(meshes.size(), 1u);
  EXPECT_GT(meshes[0]->triangles.size(), 500u);
  EXPECT_EQ(meshes[0]->colors.size(), meshes[0]->vertices.size());

  // one MapUpdate per frame with the changed blocks; the union covers the map
  const auto updates = h.outputs<MapUpdate>("update");
  ASSERT_EQ(updates.size(), 4u);
  std::set<std::array<std::int32_t, 3>> blocks;
  for (const auto& u : updates) {
    EXPECT_DOUBLE_EQ(u->voxel_m, 0.02);
    for (const auto& b : u->blocks) {
      ASSERT_EQ(b.tsdf.size(), 512u);
      ASSERT_EQ(b.rgb.size(), 3 * 512u);
      blocks.insert(b.origin);
    }
  }
  EXPECT_EQ(static_cast<std::int64_t>(blocks.size()), m.leaf_count);  // no empty leaf is kept

  // files
  ASSERT_TRUE(fs::exists(dir.path / "map.vdb"));
  ASSERT_TRUE(fs::exists(dir.path / "mesh.ply"));
  ASSERT_TRUE(fs::exists(dir.path / "preview.png"));
  vdb::IoResult r;
  auto back = vdb::TsdfVolume::load((dir.path / "map.vdb").string(), &r);
  ASSERT_TRUE(back) << r.error;
  EXPECT_EQ(back->stats().active_voxels, m.active_voxels);
  const cv::Mat png = cv::imread((dir.path / "preview.png").string());
  ASSERT_EQ(png.cols, 160);
  ASSERT_EQ(png.rows, 120);
  cv::Scalar mean = cv::mean(png);
  EXPECT_GT(mean[1], 40.0);  // something green was hit
}

TEST(VdbFusionNode, FrameStrideFusesEveryNthFrame) {
  TempDir dir;
  Harness h("vdb_fusion",
            {{"pose_source", std::string("ground_truth")},
             {"frame_stride", std::int64_t{2}},
             {"preview_width", std::int64_t{32}},
             {"preview_height", std::int64_t{24}}},
            dir.path.string());
  push_orbit(h, 5);
  h.run();
  EXPECT_TRUE(h.warnings().empty());
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps.back()->frames_integrated, 3);  // seq 0, 2, 4
  EXPECT_GT(maps.back()->active_voxels, 1000);
}

TEST(VdbFusionNode, EmptyInvalidAndPoselessFramesAreCountedAndChangeNothing) {
  TempDir dir;
  Harness h("vdb_fusion",
            {{"pose_source", std::string("ground_truth")},
             {"voxel_m", 0.02},
             {"vdb_file", std::string()},
             {"mesh_file", std::string()},
             {"preview_file", std::string()}},
            dir.path.string());
  const auto scene = box_on_floor();
  const auto T = look_at(Eigen::Vector3d(1, 0.3, 0.8), Eigen::Vector3d(0, 0, 0.1));
  RgbdFrame empty = make_frame(scene, T, 0);
  empty.depth.setTo(0.0f);
  RgbdFrame no_pose = make_frame(scene, T, 1);
  no_pose.T_world_camera_gt.reset();
  h.push("frame", empty, hdr(0));
  h.push("frame", no_pose, hdr(1));
  // Nothing was fused: the run fails after the (empty) outputs are emitted.
  try {
    h.run();
    ADD_FAILURE() << "an empty map must fail the run";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("the map is empty: none of 2 frames was fused"), std::string::npos)
        << e.what();
  }
  ASSERT_EQ(h.warnings().size(), 3u);  // two frames, and the count at the end
  EXPECT_NE(h.warnings()[1].find("no ground truth"), std::string::npos) << h.warnings()[1];
  EXPECT_NE(h.warnings()[2].find("1 of 2 frames had no pose"), std::string::npos) << h.warnings()[2];
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0]->frames_integrated, 0);
  EXPECT_EQ(maps[0]->frames_skipped, 2);
  EXPECT_EQ(maps[0]->active_voxels, 0);
  EXPECT_TRUE(h.outputs<MapUpdate>("update").empty());
  EXPECT_TRUE(fs::is_empty(dir.path));
}

TEST(VdbFusionNode, PoseInputAndGatedQuality) {
  Harness h("vdb_fusion", {{"mode", std::string("wta")},
                           {"vdb_file", std::string()},
                           {"mesh_file", std::string()},
                           {"preview_file", std::string()}});
  const auto scene = box_on_floor();
  const auto T = look_at(Eigen::Vector3d(1, 0.3, 0.8), Eigen::Vector3d(0, 0, 0.1));
  for (std::uint64_t i = 0; i < 3; ++i) {
    RgbdFrame f = make_frame(scene, T, i);
    f.T_world_camera_gt.reset();  // the pose input is what counts
    h.push("frame", f, hdr(i));
    PoseStamped p;
    p.T_world_camera = T;
    p.valid = i != 1;
    p.status = "lost";
    h.push("pose", p, hdr(i));
    Quality q;
    q.score = 0.5;
    q.gated = i == 2;
    h.push("quality", q, hdr(i));
  }
  h.run();
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0]->mode, "wta");
  EXPECT_EQ(maps[0]->frames_integrated, 1);
  EXPECT_EQ(maps[0]->frames_skipped, 1);  // invalid pose
  EXPECT_EQ(maps[0]->frames_gated, 1);
  ASSERT_EQ(h.warnings().size(), 2u);  // the invalid pose, and the count at the end
  EXPECT_NE(h.warnings()[0].find("lost"), std::string::npos);
}

// With pose_source: input a frame that comes without a pose is not fused at its ground
// truth (the frames carry one): nothing falls back silently.
TEST(VdbFusionNode, FramesWithoutPoseAreNotFusedAtTheirGroundTruth) {
  Harness h("vdb_fusion",
            {{"vdb_file", std::string()}, {"mesh_file", std::string()}, {"preview_file", std::string()}});
  const auto scene = box_on_floor();
  const auto T = look_at(Eigen::Vector3d(1, 0.3, 0.8), Eigen::Vector3d(0, 0, 0.1));
  for (std::uint64_t i = 0; i < 4; ++i) {
    h.push("frame", make_frame(scene, T, i), hdr(i));  // with T_world_camera_gt
    if (i % 2 == 0) {
      PoseStamped p;
      p.T_world_camera = T;
      h.push("pose", p, hdr(i));
    }
  }
  h.close("pose");
  h.run();
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0]->frames_integrated, 2);
  EXPECT_EQ(maps[0]->frames_skipped, 2);
  ASSERT_EQ(h.warnings().size(), 3u);
  EXPECT_NE(h.warnings()[0].find("frame 1: no pose (none arrived"), std::string::npos) << h.warnings()[0];
  EXPECT_NE(h.warnings()[2].find("2 of 4 frames had no pose"), std::string::npos) << h.warnings()[2];
}

// reintegrate: final through the plugin. Frames of the box orbit arrive with streaming
// poses, every second one 6 cm and 3 degrees off its truth; the final poses (the truth)
// come after all frames, on the final_pose input that joins nothing. The map that is
// written is fused at the final poses: its mesh lies on the true surfaces; the streaming
// map (reintegrate: off, the same inputs) does not.
double mean_mesh_error(const TriangleMesh& m, const vdb::test::Scene& scene) {
  double sum = 0;
  for (const auto& v : m.vertices) sum += scene.distance(v.cast<double>());
  return m.vertices.empty() ? 1e9 : sum / static_cast<double>(m.vertices.size());
}

TEST(VdbFusionNode, ReintegrationFusesTheKeptFramesAtTheirFinalPoses) {
  const auto scene = box_on_floor();
  double error[2] = {0, 0};
  for (const bool reintegrate : {false, true}) {
    TempDir dir;
    Harness h("vdb_fusion",
              {{"voxel_m", 0.01},
               {"truncation_m", 0.04},
               {"reintegrate", std::string(reintegrate ? "final" : "off")},
               {"preview_file", std::string()}},
              dir.path.string());
    std::vector<Eigen::Isometry3d> truth;
    for (int i = 0; i < 8; ++i) {
      const double a = 0.4 * i;
      const auto seq = static_cast<std::uint64_t>(i);
      truth.push_back(
          look_at(Eigen::Vector3d(1.2 * std::cos(a), 1.2 * std::sin(a), 0.9), Eigen::Vector3d(0, 0, 0.1)));
      RgbdFrame f = make_frame(scene, truth.back(), seq);
      f.T_world_camera_gt.reset();
      h.push("frame", f, hdr(seq));
      PoseStamped streaming;
      streaming.T_world_camera = truth.back();
      if (i % 2 == 1) {
        streaming.T_world_camera.translation() += Eigen::Vector3d(0.06, -0.03, 0.02);
        streaming.T_world_camera.linear() =
            Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d::UnitZ()) * streaming.T_world_camera.linear();
      }
      h.push("pose", streaming, hdr(seq));
    }
    h.run(SIZE_MAX, false);  // every frame fused while streaming
    for (int i = 0; i < 8; ++i) {
      PoseStamped fin;
      fin.T_world_camera = truth[static_cast<std::size_t>(i)];
      h.push("final_pose", fin, hdr(static_cast<std::uint64_t>(i)));
    }
    h.run();
    if (reintegrate) {
      for (const auto& w : h.warnings()) ADD_FAILURE() << w;
    } else {  // the final poses are counted, not used
      ASSERT_EQ(h.warnings().size(), 1u);
      EXPECT_EQ(h.warnings()[0].rfind("8 final poses arrived and were not used", 0), 0u) << h.warnings()[0];
    }
    const auto maps = h.outputs<TsdfMap>("map");
    ASSERT_EQ(maps.size(), 1u);
    EXPECT_EQ(maps[0]->frames_reintegrated, reintegrate ? 8 : 0);
    EXPECT_EQ(maps[0]->frames_integrated, 8);
    const auto top = maps[0]->volume->tsdf_at(Eigen::Vector3d(0.05, 0.02, 0.3));  // the box top
    ASSERT_TRUE(top.has_value());
    if (reintegrate) {
      EXPECT_NEAR(*top, 0.0, 0.003);
    }
    error[reintegrate] = mean_mesh_error(*h.outputs<TriangleMesh>("mesh").at(0), scene);
    // the written mesh is the one emitted
    EXPECT_TRUE(fs::exists(dir.path / "mesh.ply"));
    EXPECT_TRUE(fs::exists(dir.path / "map.vdb"));
  }
  EXPECT_LT(error[1], 0.003);  // within a third of a voxel of the true surfaces
  EXPECT_GT(error[0], 2 * error[1]);
}

TEST(VdbFusionNode, ReintegrationBudgetOverflowIsCountedAndTheStreamingMapWritten) {
  Harness h("vdb_fusion", {{"pose_source", std::string("ground_truth")},
                           {"reintegrate", std::string("final")},
                           {"reintegrate_budget_mb", 0.05},
                           {"reintegrate_color", std::string("raw")},
                           {"vdb_file", std::string()},
                           {"mesh_file", std::string()},
                           {"preview_file", std::string()}});
  push_orbit(h, 4);  // 320x240: raw colour alone is 0.22 MB a frame
  for (std::uint64_t i = 0; i < 4; ++i) h.push("final_pose", PoseStamped{}, hdr(i));
  h.run();
  ASSERT_EQ(h.warnings().size(), 2u);
  EXPECT_EQ(
      h.warnings()[0].rfind("frame 0: the kept frames exceed reintegrate_budget_mb (0.05 MB after 0", 0), 0u)
      << h.warnings()[0];
  EXPECT_EQ(h.warnings()[1].rfind("re-integration did not run: 4 fused frames took more than", 0), 0u)
      << h.warnings()[1];
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0]->frames_integrated, 4);  // the streaming map, whole
  EXPECT_EQ(maps[0]->frames_reintegrated, 0);
  EXPECT_EQ(maps[0]->store_bytes, 0);
}

TEST(VdbFusionNode, ReintegrationKeepsNoDepthBeyondWhatItsStoreHolds) {
  try {
    Harness h("vdb_fusion", {{"reintegrate", std::string("final")}, {"depth_max_m", 20.0}});
    ADD_FAILURE() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("reintegrate: final keeps depth up to 13.1"), std::string::npos)
        << e.what();
  }
}

TEST(VdbFusionNode, BadPreviewPoseIsRejected) {
  EXPECT_ANY_THROW(Harness("vdb_fusion", {{"preview_pose", std::vector<double>{1, 2, 3}}}));
}

/// vdb_fusion's stereo input: the far field enters the map, the sensor's range does not.
TEST(VdbFusionStereo, FarFieldIsFusedBeyondTheSensorRangeOnly) {
  Harness h("vdb_fusion", {{"pose_source", std::string("ground_truth")},
                           {"voxel_m", 0.04},
                           {"truncation_m", 0.16},
                           {"depth_max_m", 3.0},
                           {"vdb_file", std::string()},
                           {"mesh_file", std::string()},
                           {"preview_file", std::string()}});
  const int W = 160, H = 120;
  StereoDepth s;
  s.camera = {W, H, 130.0, 130.0, 79.5, 59.5};
  s.depth = cv::Mat(H, W, CV_32F, cv::Scalar(5.0f));
  s.depth.rowRange(0, H / 2).setTo(2.0f);  // upper half: a "stereo" wall at 2 m, inside the sensor range
  s.sigma_m = cv::Mat(H, W, CV_32F, cv::Scalar(0.05f));
  s.confidence = cv::Mat(H, W, CV_32F, cv::Scalar(1.0f));
  s.color = cv::Mat(H, W, CV_8UC3, cv::Scalar(20, 200, 40));
  // the sensor frame of the same seq sees only a strip at 1 m (bottom rows)
  RgbdFrame f;
  f.depth_camera = s.camera;
  f.color_camera = s.camera;
  f.depth = cv::Mat(H, W, CV_32F, cv::Scalar(0.0f));
  f.depth.rowRange(H - 10, H).setTo(1.0f);
  f.color = s.color.clone();
  f.T_world_camera_gt = Eigen::Isometry3d::Identity();
  h.push("frame", f, hdr(0));
  h.push("stereo", s, hdr(0));
  h.run();
  EXPECT_TRUE(h.warnings().empty());
  const auto maps = h.outputs<TsdfMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  const vdb::TsdfVolume& v = *maps[0]->volume;
  EXPECT_EQ(v.stats().far_field_integrated, 1);
  EXPECT_EQ(v.stats().frames_integrated, 1);
  EXPECT_EQ(maps[0]->frames_integrated, 1);
  // the 5 m part is in the map at weight (sigma(3 m) / 0.05)^2 ~ 0.08
  const auto d5 = v.tsdf_at(Eigen::Vector3d(0.0, 0.3, 5.0));
  ASSERT_TRUE(d5.has_value());
  EXPECT_NEAR(*d5, 0.0, 0.01);
  const double w_expected = std::pow(vdb::depth_sigma_m(3.0) / 0.05, 2);
  EXPECT_NEAR(v.weight_at(Eigen::Vector3d(0.0, 0.3, 5.0)), w_expected, 1e-4);
  // the 2 m part is not
  EXPECT_EQ(v.weight_at(Eigen::Vector3d(0.0, -0.3, 2.0)), 0.0f);
}

}  // namespace
}  // namespace rgbdflow
