// examples/enhanced_rgbd_mapping.yaml runs end to end on a short synthetic sequence
// (--set camera.frames=N) and writes the trajectory, the Table-2 report and the PLYs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

int pose_lines(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::string line;
  int n = 0;
  while (std::getline(f, line))
    if (!line.empty() && line[0] != '#') ++n;
  return n;
}

TEST(EnhancedMapping, ExampleGraphRunsOnAShortSequence) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string file =
      std::string(src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT) + "/examples/enhanced_rgbd_mapping.yaml";
  const auto out = std::filesystem::temp_directory_path() / "rgbdflow_enhanced_mapping_test";
  std::filesystem::remove_all(out);
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  // Short variant: 30 frames of the room (the scene's trajectory resampled to 30 frames).
  lo.overrides = {"camera.scene=room", "camera.frames=30"};
  const GraphDef graph = load_graph_file(file, registry, lo);
  ExecutorOptions eo;
  eo.threads = 2;
  eo.output_dir = out.string();
  eo.enable_extensions = false;
  Executor ex(graph, registry, eo);
  const RunResult r = ex.run();
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;
  EXPECT_EQ(pose_lines(out / "trajectory.txt"), 30);
  EXPECT_EQ(pose_lines(out / "groundtruth.txt"), 30);
  EXPECT_EQ(pose_lines(out / "trajectory_final.txt"), 30);  // every frame, final registrations
  EXPECT_TRUE(std::filesystem::exists(out / "trajectory_icp.txt"));
  const std::string md = slurp(out / "registration.md");
  EXPECT_NE(md.find("# Registration"), std::string::npos) << md;
  EXPECT_NE(slurp(out / "registration.json").find("\"status\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "sfm_points_beyond_depth.ply"));
  EXPECT_GT(std::filesystem::file_size(out / "depth_points.ply"), 1000u);
}

}  // namespace
}  // namespace rgbdflow
