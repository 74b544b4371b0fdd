// Live mode (graph tier, real plugins): sources paced by rate_hz, and a consumer
// slower than the sensor. On a `latest` edge the source keeps its rate, frames are
// dropped (counted per edge) and the source lag stays bounded; on a lossless edge
// the same graph falls behind real time, which the lag figure shows.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using namespace std::chrono;

/// A sink that takes `sleep_ms` per frame: the stage slower than the sensor.
class SlowFrames : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<rgbdflow::RgbdFrame> kFrame{"frame", "frame"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Consumes frames slowly (tests).").traits(rgbdflow::kSink).input(kFrame);
    s.param("sleep_ms", 50, "work per frame").range(0, 10000).unit("ms");
  }
  explicit SlowFrames(const rgbdflow::NodeConfig& c) : sleep_ms_(c.params.get<int>("sleep_ms")) {}
  void process(rgbdflow::Context& ctx) override {
    (void)ctx.get(kFrame);
    std::this_thread::sleep_for(milliseconds(sleep_ms_));
  }

 private:
  int sleep_ms_;
};

struct LiveRun {
  rgbdflow::RunResult result;
  std::vector<double> lag_ms;  ///< graph lag of each metrics snapshot
  std::vector<std::size_t> depth;
  double wall_s = 0;
};

LiveRun run(const std::string& yaml) {
  rgbdflow::Registry registry;
  registry.add_node<SlowFrames>("test_slow_frames");
  rgbdflow::PluginLoader loader;
  rgbdflow::LoadOptions lo;
  lo.loader = &loader;
  const rgbdflow::GraphDef g = rgbdflow::load_graph_string(yaml, registry, lo, "live_mode_test");
  LiveRun r;
  std::mutex mu;
  rgbdflow::ExecutorOptions o;
  o.threads = 2;
  o.enable_extensions = false;
  o.metrics_period_s = 0.1;
  o.on_metrics = [&](const rgbdflow::MetricsSnapshot& m) {
    std::lock_guard lock(mu);
    r.lag_ms.push_back(m.lag_ms);
    for (const auto& e : m.edges)
      if (e.to == "slow.frame") r.depth.push_back(e.depth);
  };
  rgbdflow::Executor ex(g, registry, o);
  const auto t0 = steady_clock::now();
  r.result = ex.run();
  r.wall_s = duration<double>(steady_clock::now() - t0).count();
  return r;
}

const rgbdflow::EdgeMetrics& edge(const rgbdflow::RunResult& r, const std::string& to) {
  for (const auto& e : r.metrics.edges)
    if (e.to == to) return e;
  throw std::runtime_error("no edge to " + to);
}

std::string graph(const std::string& camera, const std::string& policy, int sleep_ms) {
  return "graph: live\nnodes:\n  camera:\n" + camera +
         "  slow:\n    type: test_slow_frames\n"
         "    inputs: { frame: { from: camera.frame, " +
         policy + " } }\n    params: { sleep_ms: " + std::to_string(sleep_ms) + " }\n";
}

const std::string kSynthetic =
    "    type: synthetic_rgbd\n"
    "    params: { scene: room, frames: 60, width: 80, height: 60, color_width: 80, color_height: 60, "
    "rate_hz: 30 }\n";

TEST(LiveMode, PacedSourceWithSlowConsumerOnLatestEdgeKeepsLagAndDepthBounded) {
  const LiveRun r = run(graph(kSynthetic, "policy: latest", 100));
  ASSERT_EQ(r.result.status, rgbdflow::RunStatus::kOk) << r.result.error;
  // 60 frames at 30 Hz: the source needs 59/30 s whatever the consumer does, and
  // never emits a frame before its time.
  EXPECT_GE(r.wall_s, 59.0 / 30.0);
  const auto& e = edge(r.result, "slow.frame");
  EXPECT_EQ(e.delivered, 60u);
  EXPECT_LE(e.high_water, 1u) << "a latest edge holds one frame";
  for (std::size_t d : r.depth) EXPECT_LE(d, 1u);
  // The consumer takes 100 ms per frame: about one in three frames is consumed,
  // the rest is dropped and counted.
  EXPECT_GE(e.dropped_full, 30u);
  EXPECT_LE(e.dropped_full, 52u);
  // Lag: a frame waits at most one consumer step (100 ms) in the queue.
  EXPECT_GT(e.lag_p50_ms, 0.0);
  EXPECT_LT(e.lag_p99_ms, 250.0) << "bounded by one consumer step, not by the run length";
  ASSERT_GE(r.lag_ms.size(), 10u);
  for (double lag : r.lag_ms) EXPECT_LT(lag, 250.0);
}

TEST(LiveMode, SameGraphOnALosslessEdgeFallsBehindRealTime) {
  // The control: the test above fails if the edge does not drop. The source is held
  // back by the full queue, so frames leave later and later behind their time.
  const LiveRun r = run(graph(kSynthetic, "queue: 4, policy: block", 100));
  ASSERT_EQ(r.result.status, rgbdflow::RunStatus::kOk) << r.result.error;
  const auto& e = edge(r.result, "slow.frame");
  EXPECT_EQ(e.dropped_full, 0u);
  EXPECT_GE(r.wall_s, 60 * 0.1) << "every frame consumed at 100 ms";
  // The last frames are ~4 s behind their due time (6 s of work for 2 s of frames).
  EXPECT_GT(e.lag_p99_ms, 2000.0);
  ASSERT_FALSE(r.lag_ms.empty());
  EXPECT_GT(r.lag_ms.back(), 2000.0);
  EXPECT_GT(r.lag_ms.back(), r.lag_ms[r.lag_ms.size() / 4] + 500.0) << "lag grows with the run";
}

// `late: skip` on the source: a sensor's driver drops the frames the graph was too slow
// for. The same lossless edge as above then keeps near real time: the source passes
// over the frames whose successor is due (counted in its end-of-run warning), every
// frame it emits is consumed, and the lag stays within about one consumer step.
TEST(LiveMode, LateSkipOnTheSourceKeepsALosslessGraphNearRealTime) {
  std::string camera = kSynthetic;
  camera.replace(camera.find("rate_hz: 30 }"), 13, "rate_hz: 30, late: skip }");
  const LiveRun r = run(graph(camera, "queue: 1, policy: block", 100));
  ASSERT_EQ(r.result.status, rgbdflow::RunStatus::kOk) << r.result.error;
  const auto& e = edge(r.result, "slow.frame");
  EXPECT_EQ(e.dropped_full, 0u) << "a lossless edge";
  EXPECT_GE(e.delivered, 10u);
  EXPECT_LE(e.delivered, 40u) << "about one in three frames taken, the others skipped";
  EXPECT_LT(r.wall_s, 4.0) << "2 s of frames, not 6 s of work";
  EXPECT_LT(e.lag_p99_ms, 400.0);
  ASSERT_FALSE(r.lag_ms.empty());
  for (double lag : r.lag_ms) EXPECT_LT(lag, 400.0);
  for (const auto& n : r.result.metrics.nodes) {
    if (n.name == "camera") {
      EXPECT_GE(n.warnings, 1u) << "the skipped frames are reported";
    }
  }
}

TEST(LiveMode, TumSourcePacedByItsStamps) {
  const char* data = std::getenv("RGBDFLOW_TEST_DATA");
  const std::string dir = std::string(data ? data : "") + "/kitchen-50";
  if (!data || !std::filesystem::exists(dir + "/rgb.txt")) GTEST_SKIP() << "kitchen-50 not found";
  // 20 frames at 40 frames/s of wall time: the source needs 19/40 s at least.
  const std::string camera =
      "    type: tum_rgbd\n    params: { path: \"" + dir + "\", max_frames: 20, rate_hz: 40 }\n";
  const LiveRun r = run(graph(camera, "policy: latest", 0));
  ASSERT_EQ(r.result.status, rgbdflow::RunStatus::kOk) << r.result.error;
  EXPECT_EQ(edge(r.result, "slow.frame").delivered, 20u);
  EXPECT_GE(r.wall_s, 19.0 / 40.0);
}

}  // namespace
