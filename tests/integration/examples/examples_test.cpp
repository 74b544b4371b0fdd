// Every example graph in examples/ and every node's example (nodes/<type>/example.yaml)
// runs end to end on a short sequence (every synthetic_rgbd source limited to a few
// frames) with the DDS extension off. For
// each run: no queue ever held more than its capacity, and the main job's map was
// built from its own trajectory (every pose paired with its frame, none late).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow {
namespace {

namespace fs = std::filesystem;

fs::path source_dir() {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  return src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT;
}

/// Where the tests read real frames (as the examples do: $RGBDFLOW_TEST_DATA).
fs::path data_dir() {
  const char* data = std::getenv("RGBDFLOW_TEST_DATA");
  return data ? data : "../shared/data";
}

/// examples/*.yaml, then nodes/*/example.yaml, as paths relative to the source tree.
std::vector<std::string> example_files() {
  std::vector<std::string> files, node_files;
  for (const auto& e : fs::directory_iterator(source_dir() / "examples"))
    if (e.path().extension() == ".yaml") files.push_back("examples/" + e.path().filename().string());
  for (const auto& e : fs::directory_iterator(source_dir() / "nodes"))
    if (fs::exists(e.path() / "example.yaml"))
      node_files.push_back("nodes/" + e.path().filename().string() + "/example.yaml");
  std::sort(files.begin(), files.end());
  std::sort(node_files.begin(), node_files.end());
  files.insert(files.end(), node_files.begin(), node_files.end());
  return files;
}

/// "examples/box_dimensioning.yaml" -> "box_dimensioning"; "nodes/ply_writer/example.yaml"
/// -> "nodes_ply_writer".
std::string example_name(const std::string& file) {
  const fs::path p(file);
  if (p.filename() == "example.yaml") return "nodes_" + p.parent_path().filename().string();
  return p.stem().string();
}

struct ExampleRun {
  bool skipped = false;  ///< it reads real frames and kitchen-50 is absent
  RunResult result;
  fs::path out;
};

/// Loads `file`, runs the first `frames` frames of every source with two workers.
ExampleRun run_example(const std::string& file, int frames) {
  const fs::path path = source_dir() / file;
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  const GraphDef probe = load_graph_file(path.string(), registry, lo);
  for (const auto& n : probe.nodes) {
    if (n.type == "synthetic_rgbd") lo.overrides.push_back(n.name + ".max_frames=" + std::to_string(frames));
    if (n.type == "tum_rgbd") {  // real frames: the first `frames` of kitchen-50
      if (!fs::exists(data_dir() / "kitchen-50")) return {true, {}, {}};
      lo.overrides.push_back(n.name + ".path=" + (data_dir() / "kitchen-50").string());
      lo.overrides.push_back(n.name + ".max_frames=" + std::to_string(frames));
    }
  }
  const GraphDef graph = load_graph_file(path.string(), registry, lo);
  ExampleRun run;
  run.out = fs::temp_directory_path() / ("rgbdflow_examples_test_" + example_name(file));
  fs::remove_all(run.out);
  fs::create_directories(run.out);  // as `rgbdflow run --out` does
  ExecutorOptions eo;
  eo.threads = 2;
  eo.output_dir = run.out.string();
  eo.enable_extensions = false;
  Executor ex(graph, registry, eo);
  run.result = ex.run();
  return run;
}

class ExampleGraph : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleGraph, RunsWithEveryQueueWithinItsCapacity) {
  const std::string file = GetParam();
  if (file == "examples/split_fusion.yaml")
    GTEST_SKIP() << "its source is another process (split_capture.yaml)";
  const ExampleRun run = run_example(file, 24);
  if (run.skipped) GTEST_SKIP() << "it reads real frames and kitchen-50 is absent";
  ASSERT_EQ(run.result.status, RunStatus::kOk) << file << ": " << run.result.error;
  for (const auto& e : run.result.metrics.edges) {
    EXPECT_LE(e.high_water, e.capacity) << file << ": " << e.from << " -> " << e.to;
    EXPECT_EQ(e.late, 0u) << file << ": " << e.from << " -> " << e.to << " went without its partner";
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleGraph, ::testing::ValuesIn(example_files()), [](const auto& info) {
  std::string name = example_name(info.param);
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
});

// The main job's map comes from its own trajectory: every frame waits for its pose
// (trajectory.pose is a held output), none goes without it, and none is fused at its
// ground truth; the far SFM points reach the map while it streams, none dropped; and at
// the end every final pose reaches the map (fuse.final_pose joins nothing: none is
// dropped as unmatched) before it is written, re-integrated (no warning from fuse: a
// re-integration that could not run warns).
TEST(MainJob, MapIsFusedFromTheEstimatedTrajectory) {
  const ExampleRun run = run_example("examples/enhanced_rgbd_mapping.yaml", 40);
  ASSERT_EQ(run.result.status, RunStatus::kOk) << run.result.error;
  bool found = false, points = false, final_poses = false;
  for (const auto& e : run.result.metrics.edges) {
    if (e.to == "fuse.final_pose") {
      final_poses = true;
      EXPECT_EQ(e.delivered, 40u);
      EXPECT_EQ(e.dropped_unmatched, 0u);
    }
    if (e.to == "fuse.points") {
      points = true;
      EXPECT_GT(e.delivered, 0u) << e.from << " -> fuse.points";
      EXPECT_EQ(e.dropped_unmatched, 0u) << e.from << " -> fuse.points";
    }
    if (e.to != "fuse.pose") continue;
    found = true;
    EXPECT_EQ(e.delivered, 40u);
    EXPECT_EQ(e.dropped_unmatched, 0u);
    EXPECT_EQ(e.late, 0u);
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(points);
  EXPECT_TRUE(final_poses);
  for (const auto& n : run.result.metrics.nodes)
    if (n.name == "fuse") {
      EXPECT_EQ(n.warnings, 0u) << "a frame went unfused";
    }
  EXPECT_GT(fs::file_size(run.out / "mesh.ply"), 10000u);
}

}  // namespace
}  // namespace rgbdflow
