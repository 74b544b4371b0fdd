// The main job on real frames is deterministic: examples/enhanced_rgbd_mapping_tum.yaml on
// kitchen-50 gives bit-identical streaming and final trajectories and the same mesh with
// one and with two executor threads (two runs: also run to run) (seeded RANSAC, FLANN
// trees from a fixed RNG state, keypoints in image order, Ceres on one thread, each
// streaming pose composed with the data up to its own frame: the graph's
// `trajectory.release: adaptive`, on these frames never degenerate, so as `answered`).
// The colour parameters are relaxed so that kitchen-50's short chains get a scale and the whole
// colour path (registrations, colour edges, streaming pose-graph solves) runs; with the
// defaults no scale is accepted there. Skips when kitchen-50 ($RGBDFLOW_TEST_DATA or
// /work/shared/data) is absent. The same again with `trajectory.release: covered`.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <string>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

std::string kitchen50() {
  const char* d = std::getenv("RGBDFLOW_TEST_DATA");
  return std::string(d ? d : "/work/shared/data") + "/kitchen-50";
}

struct Poses {
  std::map<std::uint64_t, Eigen::Matrix4d> streaming, final_poses;
  int valid_registrations = 0;
  std::string mesh;  ///< mesh.ply of the map, bytes
};

Poses run(int threads, const std::string& extra = "") {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string file =
      std::string(src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT) + "/examples/enhanced_rgbd_mapping_tum.yaml";
  const auto out = std::filesystem::temp_directory_path() /
                   ("rgbdflow_determinism_test_" + std::to_string(threads) + (extra.empty() ? "" : "_extra"));
  std::filesystem::remove_all(out);
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  lo.overrides = {"camera.path=" + kitchen50(), "sift.contrast_threshold=0.02", "tri.min_common_tracks=8",
                  "pauta.max_relative_sigma=0.5", "tri.max_range_sigma=0"};
  if (!extra.empty()) lo.overrides.push_back(extra);
  const GraphDef graph = load_graph_file(file, registry, lo);
  Poses p;
  std::mutex m;
  ExecutorOptions eo;
  eo.threads = threads;
  eo.output_dir = out.string();
  eo.enable_extensions = false;
  const auto tap = [&](std::map<std::uint64_t, Eigen::Matrix4d>& into) {
    return [&](const Packet& packet) {
      std::lock_guard<std::mutex> l(m);
      into[packet.header().seq] = packet.as<PoseStamped>()->T_world_camera.matrix();
    };
  };
  eo.taps.push_back({"trajectory.pose", tap(p.streaming)});
  eo.taps.push_back({"trajectory.final_pose", tap(p.final_poses)});
  eo.taps.push_back({"besl.registration", [&](const Packet& packet) {
                       std::lock_guard<std::mutex> l(m);
                       p.valid_registrations += packet.as<Registration>()->valid ? 1 : 0;
                     }});
  Executor ex(graph, registry, eo);
  const RunResult r = ex.run();
  EXPECT_EQ(r.status, RunStatus::kOk) << r.error;
  std::ifstream mesh(out / "mesh.ply", std::ios::binary);
  p.mesh.assign(std::istreambuf_iterator<char>(mesh), std::istreambuf_iterator<char>());
  return p;
}

void expect_identical(const std::map<std::uint64_t, Eigen::Matrix4d>& a,
                      const std::map<std::uint64_t, Eigen::Matrix4d>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (const auto& [seq, T] : a) {
    const auto it = b.find(seq);
    ASSERT_NE(it, b.end()) << what << " " << seq;
    EXPECT_EQ(std::memcmp(T.data(), it->second.data(), sizeof(double) * 16), 0)
        << what << " frame " << seq << " differs by " << (T - it->second).norm();
  }
}

TEST(Determinism, MainJobOnKitchen50IsBitIdenticalForAnyThreadCount) {
  if (!std::filesystem::exists(kitchen50() + "/rgb.txt")) GTEST_SKIP() << "kitchen-50 not found";
  const Poses one = run(1), two = run(2);
  ASSERT_EQ(one.final_poses.size(), 50u);
  EXPECT_GT(one.valid_registrations, 0) << "the colour path did not run";
  EXPECT_EQ(one.valid_registrations, two.valid_registrations);
  EXPECT_FALSE(one.mesh.empty());
  EXPECT_TRUE(one.mesh == two.mesh) << "mesh.ply differs";
  expect_identical(one.streaming, two.streaming, "streaming, 1 vs 2 threads");
  expect_identical(one.final_poses, two.final_poses, "final, 1 vs 2 threads");
}

// The graph's release lets each streaming pose leave once the colour chain has passed
// its frame (Context::input_complete_upto), which depends on timing; the poses must not.
// The same with `release: covered`: a frame waits for the colour answer covering it and
// is composed with the data up to it.
TEST(Determinism, CoveredReleaseOnKitchen50IsBitIdenticalForAnyThreadCount) {
  if (!std::filesystem::exists(kitchen50() + "/rgb.txt")) GTEST_SKIP() << "kitchen-50 not found";
  const Poses one = run(1, "trajectory.release=covered"), two = run(2, "trajectory.release=covered");
  ASSERT_EQ(one.streaming.size(), 50u);
  EXPECT_GT(one.valid_registrations, 0) << "the colour path did not run";
  expect_identical(one.streaming, two.streaming, "streaming (covered), 1 vs 2 threads");
  expect_identical(one.final_poses, two.final_poses, "final (covered), 1 vs 2 threads");
}

}  // namespace
}  // namespace rgbdflow
