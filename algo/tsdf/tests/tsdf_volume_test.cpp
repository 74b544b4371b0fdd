// Algorithm tests of the sparse TSDF (algo/tsdf): analytic scenes with
// exact truth, fused from known poses without noise (except where noise is the point).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "analytic_scene.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow::vdb {
namespace {

using test::Box;
using test::look_at;
using test::Plane;
using test::Scene;

DepthObservation observe(const Scene& scene, const PinholeCamera& K, const Eigen::Isometry3d& T) {
  DepthObservation obs;
  obs.depth = scene.render(K, T);
  obs.depth_camera = K;
  obs.T_world_camera = T;
  return obs;
}

struct MeshError {
  double max = 0, mean = 0, p99 = 0;
  std::size_t n = 0;
};
MeshError mesh_error(const Mesh& mesh, const Scene& scene) {
  std::vector<double> e;
  for (const auto& v : mesh.vertices) e.push_back(scene.distance(v.cast<double>()));
  MeshError r;
  r.n = e.size();
  if (e.empty()) return r;
  std::sort(e.begin(), e.end());
  r.max = e.back();
  r.p99 = e[static_cast<std::size_t>(0.99 * static_cast<double>(e.size() - 1))];
  for (double x : e) r.mean += x;
  r.mean /= static_cast<double>(e.size());
  return r;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("rgbdflow_vdb_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(TsdfVolume, PlaneMeshWithinHalfAVoxel) {
  TsdfOptions opt;
  opt.voxel_m = 0.01;
  opt.truncation_m = 0.04;
  opt.color = false;
  TsdfVolume vol(opt);
  // a tilted plane, seen from five poses
  Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0.2, -0.1, 1.0).normalized(), 1.5});
  const PinholeCamera K = test::test_camera();
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d eye(0.1 * i - 0.2, 0.05 * i, 0.0);
    const auto r = vol.integrate(
        observe(scene, K, look_at(eye, Eigen::Vector3d(0.2, 0.0, 1.5), Eigen::Vector3d(0, -1, 0))));
    ASSERT_TRUE(r.integrated) << r.status;
    EXPECT_GT(r.voxels_updated, 1000);
  }
  const Mesh mesh = vol.extract_mesh();
  ASSERT_GT(mesh.triangles.size(), 1000u);
  const MeshError err = mesh_error(mesh, scene);
  EXPECT_LT(err.max, 0.5 * opt.voxel_m) << "mean " << err.mean;
  // front faces point to the cameras (towards -z in world here)
  int toward = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);
    if (n.z() < 0) ++toward;
  }
  EXPECT_GT(toward, static_cast<int>(0.99 * static_cast<double>(mesh.triangles.size())));
  EXPECT_EQ(vol.stats().frames_integrated, 5);
}

TEST(TsdfVolume, BoxMeshWithinHalfAVoxel) {
  TsdfOptions opt;
  opt.voxel_m = 0.01;
  opt.truncation_m = 0.03;
  opt.color = false;
  TsdfVolume vol(opt);
  Scene scene;
  scene.boxes.push_back({Eigen::Vector3d(-0.2, -0.15, -0.1), Eigen::Vector3d(0.2, 0.15, 0.1)});
  const PinholeCamera K = test::test_camera();
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    const Eigen::Vector3d eye(1.2 * std::cos(a), 1.2 * std::sin(a), 0.6 + 0.2 * std::sin(3 * a));
    ASSERT_TRUE(vol.integrate(observe(scene, K, look_at(eye, Eigen::Vector3d::Zero()))).integrated);
  }
  const Mesh mesh = vol.extract_mesh();
  ASSERT_GT(mesh.triangles.size(), 1000u);
  const MeshError err = mesh_error(mesh, scene);
  std::printf("box mesh: %zu vertices, error mean %.2f mm, p99 %.2f mm, max %.2f mm\n", err.n, 1e3 * err.mean,
              1e3 * err.p99, 1e3 * err.max);
  EXPECT_LT(err.p99, 0.5 * opt.voxel_m);
  EXPECT_LT(err.mean, 0.2 * opt.voxel_m);
  EXPECT_LT(err.max, 1.0 * opt.voxel_m);
}

/// A plane seen twice from the same pose: a sharp frame and a noisy (blurred) one.
double fused_plane_error(FusionMode mode, bool noisy_first) {
  TsdfOptions opt;
  opt.voxel_m = 0.01;
  opt.truncation_m = 0.04;
  opt.mode = mode;
  opt.color = false;
  TsdfVolume vol(opt);
  Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), 1.2});
  const PinholeCamera K = test::test_camera(320, 240);
  const Eigen::Isometry3d T =
      look_at(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, -1, 0));
  DepthObservation sharp = observe(scene, K, T);
  sharp.score = 1.0;
  DepthObservation noisy = observe(scene, K, T);
  noisy.depth = noisy.depth.clone();
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.012f);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) noisy.depth.at<float>(v, u) += noise(rng) + 0.01f;
  noisy.score = 0.2;
  for (int i = 0; i < 3; ++i) {
    if (noisy_first) vol.integrate(noisy);
    vol.integrate(sharp);
    if (!noisy_first) vol.integrate(noisy);
  }
  double sum = 0;
  int n = 0;
  for (int v = 20; v < K.height - 20; v += 4)
    for (int u = 20; u < K.width - 20; u += 4) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const Eigen::Vector3d p = T * (ray * 1.2);
      const auto d = vol.tsdf_at(p);
      if (!d) continue;
      sum += std::abs(*d);  // the surface is at p: the map should read 0 there
      ++n;
    }
  EXPECT_GT(n, 1000);
  return sum / n;
}

TEST(TsdfVolume, WinnerTakeAllKeepsTheSharpObservation) {
  for (bool noisy_first : {false, true}) {
    const double e_weighted = fused_plane_error(FusionMode::kWeighted, noisy_first);
    const double e_wta = fused_plane_error(FusionMode::kWta, noisy_first);
    std::printf("noisy first %d: mean |tsdf| at the true surface: weighted %.2f mm, wta %.2f mm\n",
                noisy_first, 1e3 * e_weighted, 1e3 * e_wta);
    EXPECT_LT(e_wta, 0.5 * e_weighted);
    EXPECT_LT(e_wta, 0.001);
  }
}

TEST(TsdfVolume, WtaFallbackPrefersTheCloserView) {
  // Without scores, wta keeps the observation of the lower depth noise (closer range).
  TsdfOptions opt;
  opt.mode = FusionMode::kWta;
  opt.color = false;
  TsdfVolume vol(opt);
  Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), 2.0});
  const PinholeCamera K = test::test_camera();
  const auto near = look_at(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, -1, 0));
  const auto far = look_at(Eigen::Vector3d(0, 0, -1.0), Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, -1, 0));
  vol.integrate(observe(scene, K, near));
  DepthObservation bad = observe(scene, K, far);
  bad.depth = bad.depth.clone() + 0.02;  // biased far frame
  vol.integrate(bad);
  const auto d = vol.tsdf_at(Eigen::Vector3d(0.01, 0.02, 2.0));
  ASSERT_TRUE(d.has_value());
  EXPECT_LT(std::abs(*d), 0.002);
}

TEST(TsdfVolume, EmptyAndInvalidFramesChangeNothing) {
  TsdfOptions opt;
  TsdfVolume vol(opt);
  Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), 1.0});
  const PinholeCamera K = test::test_camera();
  const auto T = look_at(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, -1, 0));
  ASSERT_TRUE(vol.integrate(observe(scene, K, T)).integrated);
  const TsdfStats before = vol.stats();
  vol.take_dirty_blocks();

  DepthObservation empty;
  EXPECT_FALSE(vol.integrate(empty).integrated);
  DepthObservation invalid = observe(scene, K, T);
  invalid.depth.setTo(0.0f);
  invalid.depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  invalid.depth.at<float>(1, 1) = 65.535f;  // Kinect 65535 mm
  const IntegrateResult r = vol.integrate(invalid);
  EXPECT_FALSE(r.integrated);
  EXPECT_FALSE(r.status.empty());

  const TsdfStats after = vol.stats();
  EXPECT_EQ(after.active_voxels, before.active_voxels);
  EXPECT_EQ(after.leaf_count, before.leaf_count);
  EXPECT_EQ(after.frames_integrated, 1);
  EXPECT_EQ(after.frames_skipped, 2);
  EXPECT_TRUE(vol.take_dirty_blocks().empty());
}

TEST(TsdfVolume, VdbFileRoundTrips) {
  for (FusionMode mode : {FusionMode::kWeighted, FusionMode::kWta}) {
    TsdfOptions opt;
    opt.mode = mode;
    opt.voxel_m = 0.02;
    opt.truncation_m = 0.06;
    TsdfVolume vol(opt);
    Scene scene;
    scene.boxes.push_back({Eigen::Vector3d(-0.2, -0.2, -0.2), Eigen::Vector3d(0.2, 0.2, 0.2)});
    const PinholeCamera K = test::test_camera();
    DepthObservation obs = observe(scene, K, look_at(Eigen::Vector3d(1, 0.5, 0.4), Eigen::Vector3d::Zero()));
    obs.color = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(10, 20, 30));
    obs.color_camera = K;
    vol.integrate(obs);
    const std::string path = temp_path("roundtrip.vdb");
    const IoResult w = vol.save(path);
    ASSERT_TRUE(w.ok) << w.error;
    IoResult rr;
    auto back = TsdfVolume::load(path, &rr);
    ASSERT_TRUE(back) << rr.error;
    EXPECT_EQ(back->options().voxel_m, opt.voxel_m);
    EXPECT_EQ(back->options().truncation_m, opt.truncation_m);
    EXPECT_EQ(back->options().mode, mode);
    EXPECT_TRUE(back->options().color);
    EXPECT_EQ(back->stats().active_voxels, vol.stats().active_voxels);
    EXPECT_GT(back->stats().active_voxels, 1000);
    std::vector<std::tuple<Eigen::Vector3i, float, float>> a, b;
    vol.for_each_voxel([&](const Eigen::Vector3i& c, float d, float wt) { a.emplace_back(c, d, wt); });
    back->for_each_voxel([&](const Eigen::Vector3i& c, float d, float wt) { b.emplace_back(c, d, wt); });
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(std::get<0>(a[i]), std::get<0>(b[i]));
      ASSERT_EQ(std::get<1>(a[i]), std::get<1>(b[i]));
      ASSERT_EQ(std::get<2>(a[i]), std::get<2>(b[i]));
    }
    std::filesystem::remove(path);
  }
  IoResult missing;
  EXPECT_EQ(TsdfVolume::load("/nonexistent/map.vdb", &missing), nullptr);
  EXPECT_FALSE(missing.error.empty());
}

TEST(TsdfVolume, PointsBeyondTheDepthRangeAreFused) {
  TsdfOptions opt;
  opt.depth_max_m = 3.0;
  TsdfVolume vol(opt);
  // a wall at 6 m: no depth pixel reaches it, triangulated points do
  std::vector<Eigen::Vector3f> pts;
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) pts.emplace_back(0.02f * i, 0.02f * j, 6.0f);
  const IntegrateResult r = vol.integrate_points(pts, {}, Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.integrated);
  EXPECT_EQ(vol.stats().points_integrated, static_cast<std::int64_t>(pts.size()));
  EXPECT_GT(vol.weight_at(Eigen::Vector3d(0.1, 0.1, 6.0)), 0.0f);
  const auto d_front = vol.tsdf_at(Eigen::Vector3d(0.1, 0.1, 5.98));
  const auto d_back = vol.tsdf_at(Eigen::Vector3d(0.1, 0.1, 6.02));
  ASSERT_TRUE(d_front && d_back);
  EXPECT_NEAR(*d_front, 0.02, 0.003);
  EXPECT_NEAR(*d_back, -0.02, 0.003);
  EXPECT_FALSE(vol.take_dirty_blocks().empty());
  EXPECT_GT(vol.extract_mesh().triangles.size(), 100u);
}

TEST(TsdfVolume, DirtyBlocksAndReadBlock) {
  TsdfVolume vol(TsdfOptions{});
  Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), 1.0});
  const PinholeCamera K = test::test_camera();
  const IntegrateResult r = vol.integrate(observe(
      scene, K, look_at(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, -1, 0))));
  const auto blocks = vol.take_dirty_blocks();
  EXPECT_GT(blocks.size(), 10u);
  EXPECT_LE(static_cast<std::int64_t>(blocks.size()), r.leaves_touched);
  EXPECT_TRUE(vol.take_dirty_blocks().empty());
  std::vector<float> d(TsdfVolume::kLeafVoxels), w(TsdfVolume::kLeafVoxels);
  ASSERT_TRUE(vol.read_block(blocks.front(), d.data(), w.data()));
  EXPECT_GT(*std::max_element(w.begin(), w.end()), 0.0f);
  EXPECT_FALSE(vol.read_block(Eigen::Vector3i(800, 800, 800), d.data(), w.data()));
}

TEST(TsdfVolume, MeshColoursAndPreview) {
  TsdfOptions opt;
  TsdfVolume vol(opt);
  Scene scene;
  scene.planes.push_back({Eigen::Vector3d(0, 0, 1), 1.0});
  scene.boxes.push_back({Eigen::Vector3d(-0.1, -0.1, 0.8), Eigen::Vector3d(0.1, 0.1, 1.0)});
  const PinholeCamera K = test::test_camera();
  const auto T = look_at(Eigen::Vector3d(0, 0.2, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, -1, 0));
  DepthObservation obs = observe(scene, K, T);
  obs.color = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(0, 0, 255));
  obs.color_camera = K;
  vol.integrate(obs);
  const Mesh mesh = vol.extract_mesh();
  ASSERT_EQ(mesh.colors.size(), mesh.vertices.size());
  int red = 0;
  for (const auto& c : mesh.colors) red += (c[0] > 200 && c[2] < 50);
  EXPECT_GT(red, static_cast<int>(0.9 * static_cast<double>(mesh.colors.size())));

  RenderOptions ro;
  ro.width = 160;
  ro.height = 120;
  ro.T_world_camera = T;
  ro.fov_y_deg = 2 * std::atan(0.5 * K.height / K.fy) * 180 / M_PI;
  const RenderResult img = vol.render(ro);
  EXPECT_GT(img.hit_pixels, static_cast<std::int64_t>(0.8 * 160 * 120));
  RenderOptions automatic;
  automatic.view_hint = T;
  EXPECT_GT(vol.render(automatic).hit_pixels, 1000);
}

}  // namespace
}  // namespace rgbdflow::vdb
