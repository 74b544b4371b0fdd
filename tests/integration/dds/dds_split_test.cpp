// The two-process split (examples/split_capture.yaml + split_fusion.yaml) run as two
// `rgbdflow run` processes, watched by `rgbdflow monitor` (piped line output parsed).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "dds_test_util.hpp"

namespace fs = std::filesystem;
using rgbdflow::dds::test::Child;

namespace {

const std::string kRgbdflow = RGBDFLOW_BIN;

std::string source_dir() {
  const char* s = std::getenv("RGBDFLOW_SOURCE_DIR");
  return s ? s : RGBDFLOW_SOURCE_DIR_FALLBACK;
}

std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> out;
  std::istringstream is(line);
  std::string tok;
  is >> out["kind"];
  while (is >> tok) {
    const auto eq = tok.find('=');
    if (eq != std::string::npos) out[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  return out;
}

}  // namespace

TEST(DdsSplit, CaptureAndFusionInTwoProcessesWithMonitor) {
  const std::string domain = std::to_string(rgbdflow::dds::test::unique_domain());
  setenv("RGBDFLOW_DDS_DOMAIN", domain.c_str(), 1);  // inherited by every child
  const fs::path out =
      fs::temp_directory_path() / ("rgbdflow_split_" + domain + "_" + std::to_string(getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string examples = source_dir() + "/examples/";

  // Subscriber first, then the monitor, then the publisher (it waits for its reader).
  Child fusion({kRgbdflow, "run", examples + "split_fusion.yaml", "-o", out.string(), "-q"});
  Child monitor({kRgbdflow, "monitor", "--graph", "split_capture", "--count", "3", "--timeout", "60"});
  Child capture({kRgbdflow, "run", examples + "split_capture.yaml", "-q", "--set", "camera.frames=24"});
  ASSERT_TRUE(fusion.started() && monitor.started() && capture.started());

  // The monitor prints key=value lines: node, edge, topic, end.
  std::set<std::string> nodes;
  bool topic_seen = false;
  std::string line;
  while (monitor.read_line(line, 60)) {
    auto f = fields(line);
    EXPECT_EQ(f["graph"], "split_capture") << line;
    if (f["kind"] == "node") {
      nodes.insert(f["name"]);
      EXPECT_EQ(f["type"], "synthetic_rgbd");
      EXPECT_TRUE(f.count("rate_hz") && f.count("p50_ms") && f.count("p99_ms") && f.count("state")) << line;
    } else if (f["kind"] == "topic") {
      topic_seen = true;
      EXPECT_EQ(f["topic"], "rgbdflow/split/frame");
      EXPECT_EQ(f["type"], "rgbdflow::msgs::RgbdImage");
    }
  }
  EXPECT_EQ(nodes, std::set<std::string>{"camera"});
  EXPECT_TRUE(topic_seen);
  EXPECT_EQ(monitor.wait_exit(10), 0);

  EXPECT_EQ(capture.wait_exit(60), 0);
  EXPECT_EQ(fusion.wait_exit(60), 0);  // finished on the publisher's end-of-stream marker
  std::ifstream traj(out / "split_trajectory.txt");
  ASSERT_TRUE(traj.good());
  int poses = 0;
  while (std::getline(traj, line))
    if (!line.empty() && line[0] != '#') ++poses;
  EXPECT_EQ(poses, 24);  // every frame crossed the process boundary
  fs::remove_all(out);
}
