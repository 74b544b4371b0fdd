// Graph tier: YAML graphs through the real loader, executor and plugins.
// synthetic_rgbd / kitchen-50 -> gt_pose -> trajectory_writer, then `eval` of the
// written file against the ground truth gives zero error. Also checks that the
// example graphs of this area load and validate.
#include <filesystem>
#include <mutex>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::io::TimedPose;
namespace eval = rgbdflow::eval;

struct Run {
  rgbdflow::RunResult result;
  std::vector<TimedPose> tapped_gt;  ///< T_world_camera_gt of every frame, from a tap on camera.frame
};

Run run_graph(const std::string& yaml, const std::string& out_dir) {
  rgbdflow::Registry registry;
  rgbdflow::PluginLoader loader;
  rgbdflow::LoadOptions lo;
  lo.loader = &loader;
  const rgbdflow::GraphDef g = rgbdflow::load_graph_string(yaml, registry, lo, "data_graph_test");
  Run run;
  std::mutex mu;
  rgbdflow::ExecutorOptions o;
  o.threads = 2;
  o.output_dir = out_dir;
  o.enable_extensions = false;
  o.taps.emplace_back("camera.frame", [&](const rgbdflow::Packet& p) {
    const auto f = p.as<rgbdflow::RgbdFrame>();
    if (!f || !f->T_world_camera_gt) return;
    std::lock_guard<std::mutex> lock(mu);
    run.tapped_gt.push_back({f->stamp_s, *f->T_world_camera_gt});
  });
  rgbdflow::Executor ex(g, registry, o);
  run.result = ex.run();
  return run;
}

void expect_zero_error(const std::vector<TimedPose>& gt, const std::string& est_file, std::size_t n) {
  const auto est = rgbdflow::io::read_tum_trajectory(est_file);
  ASSERT_TRUE(est.ok) << est.error;
  ASSERT_EQ(est.poses.size(), n);
  for (auto a : {eval::Alignment::kNone, eval::Alignment::kRigid}) {
    const auto ate = eval::evaluate_ate(gt, est.poses, {a});
    ASSERT_TRUE(ate.ok) << ate.error;
    EXPECT_EQ(ate.stats.count, n);
    EXPECT_LT(ate.stats.max, 1e-6) << eval::alignment_name(a);
  }
  const auto rpe = eval::evaluate_rpe(gt, est.poses, {1.0, eval::DeltaUnit::kFrames});
  ASSERT_TRUE(rpe.ok) << rpe.error;
  EXPECT_LT(rpe.trans_m.max, 1e-6);
  EXPECT_LT(rpe.rot_deg.max, 1e-4);
}

TEST(DataGraph, SyntheticCorridorGroundTruthTrajectoryHasZeroError) {
  rgbdflow::test::TempDir tmp;
  const auto run = run_graph(R"(
graph: synthetic_gt
nodes:
  camera:
    type: synthetic_rgbd
    params: { scene: corridor, frames: 40, width: 160, height: 120, color_width: 160, color_height: 120 }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: out/corridor_gt.txt }
)",
                             tmp.path());
  ASSERT_EQ(run.result.status, rgbdflow::RunStatus::kOk) << run.result.error;
  ASSERT_EQ(run.tapped_gt.size(), 40u);
  expect_zero_error(run.tapped_gt, tmp.file("out/corridor_gt.txt"), 40);
  // And the corridor really moves: a wrong (e.g. constant) trajectory would fail here.
  const auto est = rgbdflow::io::read_tum_trajectory(tmp.file("out/corridor_gt.txt"));
  EXPECT_GT(
      (est.poses.back().T_world_camera.translation() - est.poses.front().T_world_camera.translation()).norm(),
      0.5);
}

TEST(DataGraph, Kitchen50GroundTruthTrajectoryMatchesDatasetFile) {
  const std::string dir = rgbdflow::test::kitchen50();
  if (dir.empty()) GTEST_SKIP() << "kitchen-50 not found";
  rgbdflow::test::TempDir tmp;
  const auto run = run_graph(R"(
graph: kitchen_gt
nodes:
  camera:
    type: tum_rgbd
    params: { path: ")" + dir + R"(" }
  gt:
    type: gt_pose
    inputs: { frame: camera.frame }
  traj:
    type: trajectory_writer
    inputs: { pose: gt.pose }
    params: { file: kitchen_gt.txt }
)",
                             tmp.path());
  ASSERT_EQ(run.result.status, rgbdflow::RunStatus::kOk) << run.result.error;
  // Ground truth: the dataset's own groundtruth.txt, not what flowed through the graph.
  const auto gt = rgbdflow::io::read_tum_trajectory(dir + "/groundtruth.txt");
  ASSERT_TRUE(gt.ok) << gt.error;
  expect_zero_error(gt.poses, tmp.file("kitchen_gt.txt"), 50);
}

TEST(DataGraph, ExampleGraphsLoad) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string root = src ? src : RGBDFLOW_DATA_TEST_SOURCE_DIR;
  for (const char* name : {"tum_trajectory.yaml", "synthetic_trajectory.yaml"}) {
    rgbdflow::Registry registry;
    rgbdflow::PluginLoader loader;
    rgbdflow::LoadOptions lo;
    lo.loader = &loader;
    const std::string path = root + "/examples/" + name;
    try {
      const auto g = rgbdflow::load_graph_file(path, registry, lo);
      EXPECT_EQ(g.nodes.size(), 3u) << path;
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
}

}  // namespace
