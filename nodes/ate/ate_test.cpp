// The ate node through its plugin: the table of a known offset trajectory, and a run
// without ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {
namespace {

namespace fs = std::filesystem;

PoseStamped at(double t, double x, double y) {
  PoseStamped p;
  p.stamp_s = t;
  p.T_world_camera.translation() = Eigen::Vector3d(x, y, 0);
  return p;
}

TEST(AteNode, WritesTheTableOfEachEstimate) {
  const fs::path dir = fs::temp_directory_path() / ("rgbdflow_ate_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "ate.md";
  {
    Harness h("ate", {{"file", file.string()}});
    h.set_align(AlignBy::kAny);
    // Two squares; `pose` is exact, `depth` off by a constant 1 cm (aligned away).
    for (int i = 0; i < 8; ++i) {
      const double t = 0.1 * i, x = (i % 4 < 2) ? 0 : 1, y = (i % 4 == 1 || i % 4 == 2) ? 1 : 0;
      Header hd;
      hd.seq = static_cast<std::uint64_t>(i);
      h.push("reference", at(t, x, y + (i >= 4 ? 0.5 : 0)), hd);
      h.push("pose", at(t, x, y + (i >= 4 ? 0.5 : 0)), hd);
      h.push("depth", at(t, x + 0.01, y + (i >= 4 ? 0.5 : 0)), hd);
    }
    h.run();
  }
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string table = ss.str();
  EXPECT_NE(table.find("| trajectory | poses | ATE RMSE mm |"), std::string::npos) << table;
  EXPECT_NE(table.find("| pose | 8 | 0.0 |"), std::string::npos) << table;   // exact
  EXPECT_NE(table.find("| depth | 8 | 0.0 |"), std::string::npos) << table;  // a pure offset: aligned away
  EXPECT_EQ(table.find("| final |"), std::string::npos) << table;            // not connected
  fs::remove_all(dir);
}

TEST(AteNode, NoGroundTruthIsANoteNotAFailure) {
  const fs::path file =
      fs::temp_directory_path() / ("rgbdflow_ate_none_" + std::to_string(::getpid()) + ".md");
  Harness h("ate", {{"file", file.string()}});
  h.set_align(AlignBy::kAny);
  Header hd;
  h.push("pose", at(0, 0, 0), hd);
  EXPECT_NO_THROW(h.run());
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace rgbdflow
