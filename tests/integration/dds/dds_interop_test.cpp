// Interoperability with a second DDS implementation: a running rgbdflow graph
// (Fast DDS, loopback transport) publishes poses and telemetry; a plain Eclipse
// Cyclone DDS C program (cyclone_reader.c, types compiled from schemas/msgs by
// Cyclone's idlc) reads them over UDP on 127.0.0.1. Checked: every pose arrives once
// (seq 0..N-1) with the values trajectory_writer wrote, quaternions with qw >= 0, both
// end-of-stream markers, telemetry naming the graph's nodes; once with the rgbdflow
// names and once with `naming: ros2` (rt/ topics, ROS 2 type names, same CDR).
// Skipped when Cyclone DDS (cyclonedds-dev) was not found at configure time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "dds_test_util.hpp"

namespace fs = std::filesystem;
using rgbdflow::dds::test::Child;

namespace {

const std::string kRgbdflow = RGBDFLOW_BIN;
const std::string kCycloneReader = CYCLONE_READER;  // "" when Cyclone DDS is absent

// Cyclone on the loopback interface only, unicast discovery to 127.0.0.1 (no
// multicast): the same reach as rgbdflow's `loopback` transport.
const char* kCycloneUri =
    "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
    "</Discovery></Domain></CycloneDDS>";

struct Pose {
  std::uint64_t seq = 0;
  double v[7] = {};  // x y z qx qy qz qw
};

double field(const std::string& line, const std::string& key) {
  const auto at = line.find(" " + key + "=");
  return at == std::string::npos ? NAN : std::atof(line.c_str() + at + key.size() + 2);
}

void run_interop(const std::string& naming) {
  if (kCycloneReader.empty()) GTEST_SKIP() << "Cyclone DDS (cyclonedds-dev) not found at configure time";
  const int frames = 40;
  const std::string domain = std::to_string(rgbdflow::dds::test::unique_domain());
  setenv("RGBDFLOW_DDS_DOMAIN", domain.c_str(), 1);
  setenv("CYCLONEDDS_URI", kCycloneUri, 1);
  const fs::path dir =
      fs::temp_directory_path() / ("rgbdflow_interop_" + naming + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // The pose QoS of examples/dds_live.yaml; the graph waits for the Cyclone reader.
  // Graph and topic names of this process only: other DDS tests on the host may run
  // graphs on the same domain.
  const std::string name = "interop_" + std::to_string(getpid()) + "_" + naming;
  const std::string topic = "rgbdflow/" + name + "/pose";
  const fs::path graph = dir / "interop.yaml";
  std::ofstream(graph)
      << "graph: " << name << "\n"
      << "extensions:\n"
      << "  dds: { transport: loopback, naming: " << naming
      << ", wait_for_subscribers: 1, wait_timeout_s: 60 }\n"
      << "nodes:\n"
      << "  camera:\n"
      << "    type: synthetic_rgbd\n"
      << "    params: { scene: corridor, width: 64, height: 48, color_width: 64, color_height: 48,\n"
      << "              max_frames: " << frames << " }\n"
      << "  gt:\n"
      << "    type: gt_pose\n"
      << "    inputs: { frame: camera.frame }\n"
      << "    publish:\n"
      << "      pose: { topic: " << topic << ", durability: transient_local, depth: 1000 }\n"
      << "  writer:\n"
      << "    type: trajectory_writer\n"
      << "    inputs: { pose: gt.pose }\n"
      << "    params: { file: poses.txt }\n";
  const std::string prefix = naming == "ros2" ? "rt/" : "";
  std::vector<std::string> reader_args{kCycloneReader, domain, prefix + topic, prefix + "rgbdflow/telemetry",
                                       name,           "90"};
  if (naming == "ros2") reader_args.push_back("ros2");
  Child reader(reader_args);
  ASSERT_TRUE(reader.started());
  ASSERT_TRUE(reader.wait_for("ready", 30));
  Child run({kRgbdflow, "run", graph.string(), "-o", dir.string(), "-q"});
  ASSERT_TRUE(run.started());

  std::vector<Pose> poses;
  std::set<std::string> nodes;
  bool pose_eos = false, telemetry_eos = false, done = false;
  std::string line;
  std::string transcript;  // what the Cyclone reader printed, for failure messages
  while (reader.read_line(line, 90)) {
    transcript += line + "\n";
    if (line.rfind("pose seq=", 0) == 0) {
      Pose p;
      p.seq = static_cast<std::uint64_t>(field(line, "seq"));
      const char* keys[] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
      for (int k = 0; k < 7; ++k) p.v[k] = field(line, keys[k]);
      poses.push_back(p);
    } else if (line.rfind("pose_eos", 0) == 0) {
      pose_eos = true;
      EXPECT_EQ(field(line, "seq"), frames) << line;  // last seq + 1
    } else if (line.rfind("telemetry ", 0) == 0) {
      EXPECT_NE(line.find(" graph=" + name + " "), std::string::npos) << line;
      std::istringstream is(line);
      std::string tok;
      while (is >> tok)
        if (tok.rfind("node=", 0) == 0) nodes.insert(tok.substr(5));
      if (line.find(" eos=1") != std::string::npos) telemetry_eos = true;
    } else if (line.rfind("done ", 0) == 0) {
      done = true;
      break;
    }
  }
  EXPECT_TRUE(done) << "the Cyclone reader did not finish:\n" << transcript;
  EXPECT_EQ(run.wait_exit(60), 0);
  EXPECT_EQ(reader.wait_exit(10), 0);
  EXPECT_TRUE(pose_eos);
  EXPECT_TRUE(telemetry_eos);
  EXPECT_EQ(nodes, (std::set<std::string>{"camera", "gt", "writer"}));

  // Every pose, in order, equal to what trajectory_writer wrote (TUM: t x y z qx qy qz qw).
  std::ifstream tum(dir / "poses.txt");
  std::vector<std::vector<double>> rows;
  for (std::string l; std::getline(tum, l);) {
    if (l.empty() || l[0] == '#') continue;
    std::istringstream is(l);
    std::vector<double> r(8);
    for (double& x : r) is >> x;
    rows.push_back(r);
  }
  // Every pose once. Arrival order is reported, not required: the graph's output taps
  // hand packets of a node whose steps ran concurrently to the writer in completion
  // order, and DDS keeps the write order; the header seq orders them.
  int out_of_order = 0;
  for (std::size_t i = 1; i < poses.size(); ++i)
    if (poses[i].seq < poses[i - 1].seq) ++out_of_order;
  std::sort(poses.begin(), poses.end(), [](const Pose& a, const Pose& b) { return a.seq < b.seq; });
  std::printf("poses received out of order: %d of %zu\n", out_of_order, poses.size());
  ASSERT_EQ(poses.size(), static_cast<std::size_t>(frames)) << transcript;
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    ASSERT_EQ(poses[i].seq, static_cast<std::uint64_t>(i)) << transcript;
    EXPECT_GE(poses[i].v[6], 0.0) << "seq " << i;
    for (int k = 0; k < 7; ++k)
      EXPECT_NEAR(poses[i].v[k], rows[i][k + 1], 1e-6) << "seq " << i << " field " << k;
  }
  fs::remove_all(dir);
}

}  // namespace

TEST(DdsInterop, CycloneDdsReadsPosesAndTelemetryOfARunningGraph) { run_interop("rgbdflow"); }

TEST(DdsInterop, CycloneDdsReadsTheRos2NamedTopics) { run_interop("ros2"); }
