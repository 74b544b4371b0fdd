// The `dds` extension driven by the real loader and executor: load-time errors name
// the port at its file:line:col before any node is constructed; a reliable subscriber
// killed mid-run costs drops on its topic, not time in the graph.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

#include "dds_test_util.hpp"
#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

using namespace rgbdflow;
using rgbdflow::dds::test::Child;

namespace {

const std::string kPeer = DDS_PEER_PATH;

struct Loaded {
  Registry registry;
  PluginLoader loader;
  GraphDef load(const std::string& yaml) {
    LoadOptions o;
    o.loader = &loader;
    return load_graph_string(yaml, registry, o, "g.yaml");
  }
};

std::string graph(const std::string& publish, int frames = 8) {
  return "graph: dds_graph_test\n"
         "extensions:\n"
         "  dds: { domain: " +
         std::to_string(dds::test::unique_domain()) +
         ", intraprocess: off }\n"
         "nodes:\n"
         "  camera:\n"
         "    type: synthetic_rgbd\n"
         "    params: { scene: room, frames: " +
         std::to_string(frames) +
         ", width: 160, height: 120, color_width: 160, color_height: 120 }\n"
         "    publish:\n" +
         publish +
         "  gt:\n"
         "    type: gt_pose\n"
         "    inputs: { frame: camera.frame }\n";
}

std::vector<Diagnostic> construct_errors(const std::string& yaml) {
  Loaded l;
  const GraphDef g = l.load(yaml);
  ExecutorOptions o;
  o.threads = 2;
  try {
    Executor ex(g, l.registry, o);
  } catch (const GraphError& e) {
    return e.diagnostics();
  }
  return {};
}

}  // namespace

TEST(DdsGraph, InvalidTopicNameIsALoadTimeErrorAtThePublishEntry) {
  const auto d = construct_errors(graph("      frame: \"rgbdflow/bad topic\"\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].loc.file, "g.yaml");
  EXPECT_EQ(d[0].loc.line, 9);  // the `frame:` key under publish
  EXPECT_NE(d[0].message.find("node 'camera' port 'frame'"), std::string::npos) << d[0].message;
  EXPECT_NE(d[0].message.find("invalid DDS topic name"), std::string::npos) << d[0].message;
}

TEST(DdsGraph, PortTypeWithoutIdlIsALoadTimeErrorNamingThePort) {
  const auto d = construct_errors(graph("      truth: rgbdflow/truth\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].loc.line, 9);
  EXPECT_NE(d[0].message.find("node 'camera' port 'truth'"), std::string::npos) << d[0].message;
  EXPECT_NE(d[0].message.find("'SyntheticTruth' has no DDS IDL type"), std::string::npos) << d[0].message;
}

// `publish:` is the extension's key: it is found by asking the extension plugins which
// keys they own (no `extensions:` section here), and the extension names a wrong port.
TEST(DdsGraph, PublishOfAnUnknownPortIsReportedByTheExtensionAtTheEntry) {
  Loaded l;
  const GraphDef g = l.load(
      "graph: p\nnodes:\n  camera:\n    type: synthetic_rgbd\n    publish:\n      frames: rgbdflow/frames\n");
  ASSERT_EQ(g.extensions.count("dds"), 1u);
  EXPECT_EQ(g.extensions.at("dds").loc.line, 5);
  try {
    check_extensions(g, l.registry);
    ADD_FAILURE() << "no error for an unknown port";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    const Diagnostic& d = e.diagnostics()[0];
    EXPECT_EQ(d.loc.line, 6);
    EXPECT_EQ(d.loc.col, 7);
    EXPECT_EQ(d.message.rfind(
                  "node 'camera' (type synthetic_rgbd) cannot publish 'frames': no such output (did you "
                  "mean 'frame'?); outputs: frame (RgbdFrame)",
                  0),
              0u)
        << d.message;
  }
}

TEST(DdsGraph, ValidateChecksTheDdsSectionWithoutRunning) {
  // `rgbdflow validate` calls check_extensions: the same diagnostics as at run time.
  {
    Loaded l;
    const GraphDef g = l.load(graph("      frame: \"rgbdflow/bad topic\"\n"));
    try {
      check_extensions(g, l.registry);
      ADD_FAILURE() << "no error for an invalid topic name";
    } catch (const GraphError& e) {
      ASSERT_EQ(e.diagnostics().size(), 1u);
      EXPECT_EQ(e.diagnostics()[0].loc.line, 9);
      EXPECT_NE(e.diagnostics()[0].message.find("invalid DDS topic name"), std::string::npos);
    }
  }
  {
    Loaded l;
    std::string yaml = graph("      frame: rgbdflow/frames\n");
    yaml.replace(yaml.find("intraprocess: off"), 17, "intraprocess: off, telemetri: on");
    const GraphDef g = l.load(yaml);
    try {
      check_extensions(g, l.registry);
      ADD_FAILURE() << "no error for an unknown option";
    } catch (const GraphError& e) {
      ASSERT_EQ(e.diagnostics().size(), 1u);
      EXPECT_NE(e.diagnostics()[0].message.find("unknown option 'telemetri'"), std::string::npos)
          << e.diagnostics()[0].message;
    }
  }
  Loaded l;
  EXPECT_NO_THROW(check_extensions(l.load(graph("      frame: rgbdflow/frames\n")), l.registry));
}

TEST(DdsGraph, KilledSubscriberDoesNotStallTheGraph) {
  const std::string domain = std::to_string(dds::test::unique_domain());
  Child peer({kPeer, "sub", domain, "rgbdflow/kill/frame", "RgbdFrame", "60"});
  ASSERT_TRUE(peer.started());
  Loaded l;
  // Reliable, KEEP_LAST 2: a dead reader that never acknowledges blocks a write for
  // up to max_blocking_time; the graph must not notice.
  const GraphDef g =
      l.load(graph("      frame: { topic: rgbdflow/kill/frame, reliability: reliable, depth: 2 }\n", 150));
  ExecutorOptions o;
  o.threads = 2;
  std::atomic<int> poses{0};
  o.taps.push_back({"gt.pose", [&](const Packet&) {
                      if (++poses == 20) peer.kill_now();  // SIGKILL mid-run: no goodbye
                    }});
  Executor ex(g, l.registry, o);
  ASSERT_TRUE(peer.wait_for("matched", 20));
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = ex.run();
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, RunStatus::kOk) << r.error;
  EXPECT_EQ(poses.load(), 150);  // every frame went through the graph
  // 150 small frames render in well under a second; blocked writes (>= 200 ms each)
  // on the graph's path would take tens of seconds. Includes drain + end-of-stream.
  EXPECT_LT(run_s, 20.0);
}

TEST(DdsSubscribeNode, EmitsPublishedPosesWithTheirHeadersAndEndsOnEndOfStream) {
  const auto domain = static_cast<std::int64_t>(dds::test::unique_domain());
  Harness h("dds_subscribe", {{"topic", std::string("test/harness_pose")},
                              {"type", std::string("PoseStamped")},
                              {"domain", domain},
                              {"timeout_s", 20.0}});
  dds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = {{"domain", std::to_string(domain)}, {"telemetry", "off"}, {"wait_for_subscribers", "1"}};
  dds::PublishRequest rq;
  rq.node = "est";
  rq.port = "pose";
  rq.type = "PoseStamped";
  rq.topic = "test/harness_pose";
  ext.configure(ctx, {rq});  // waits for the node's reader
  auto tap = ext.tap(rq);
  for (std::uint64_t seq : {5, 6, 9}) {
    PoseStamped p;
    p.T_world_camera.translation() = Eigen::Vector3d(static_cast<double>(seq), 0, 0);
    Header hd;
    hd.seq = seq;
    hd.stamp_ns = static_cast<std::int64_t>(seq) * 1000;
    hd.frame_id = "camera";
    tap->on_packet(make_packet<PoseStamped>(hd, std::make_shared<const PoseStamped>(p)));
  }
  ext.on_stop();  // end-of-stream marker
  h.run(100000);
  EXPECT_TRUE(h.finished());
  const auto& packets = h.packets("pose");
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].header().seq, 5u);
  EXPECT_EQ(packets[2].header().seq, 9u);
  EXPECT_EQ(packets[2].header().stamp_ns, 9000);
  EXPECT_EQ(packets[1].header().frame_id, "camera");
  EXPECT_DOUBLE_EQ(packets[2].as<PoseStamped>()->T_world_camera.translation().x(), 9.0);
  EXPECT_TRUE(h.packets("frame").empty());
}
