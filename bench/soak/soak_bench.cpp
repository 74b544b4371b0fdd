// Soak: live mode for a long time. A synthetic_rgbd source paced at --rate frames/s
// (rate_hz) feeds a consumer that takes --work-ms per frame (slower than the sensor)
// over a `latest` edge (--policy), through the real plugin and executor. Every
// second the process's RSS and the graph's source lag are sampled and printed. The
// consumer also records, for every frame it takes, how long after its due time it
// started on it (due: the first frame's start plus (seq - first seq) / rate). At the end
// the program prints per minute the RSS and those per-frame lags (p50 / p99 / max),
// and least-squares slopes over the run (MB/min from the samples, ms/min from every
// consumed frame), so "flat" is a measured figure. The once-a-second samples of the
// graph's lag beat against the frame period (a sawtooth of several minutes); the
// per-frame figures do not.
//
//   bench_soak [--minutes M] [--rate HZ] [--work-ms W] [--consumer spin|sleep]
//              [--policy latest|drop_oldest|block] [--width W --height H] [--threads T]
//
// Defaults: 10 minutes, 30 Hz, 50 ms per frame spent as CPU (spin; sleep: the stage
// waits instead, which keeps a shared machine's load out of the figures), latest,
// 640x480, 2 threads.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/summary.hpp"

namespace {

/// One consumed frame: when the consumer started on it (since the first consumed
/// frame) and how long after the frame's due time.
struct FrameLag {
  double t_s, lag_ms;
};
std::mutex g_lag_mu;
std::vector<FrameLag> g_lags;  ///< every frame the consumer took, in order

/// The stage slower than the sensor: `work_ms` of CPU per frame (a busy loop over
/// the depth image, so the time is spent, not slept).
class SlowConsumer : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<rgbdflow::RgbdFrame> kFrame{"frame", "frame"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Spends work_ms of CPU per frame (soak benchmark).").traits(rgbdflow::kSink).input(kFrame);
    s.param("work_ms", 50.0, "time per frame").range(0, 10000).unit("ms");
    s.param("spin", true, "spend the time as CPU (false: sleep)");
    s.param("rate_hz", 30.0, "the source's pace, for each frame's due time").range(0.001, 1e6).unit("Hz");
  }
  explicit SlowConsumer(const rgbdflow::NodeConfig& c)
      : work_ms_(c.params.get<double>("work_ms")),
        spin_(c.params.get<bool>("spin")),
        rate_hz_(c.params.get<double>("rate_hz")) {}
  void process(rgbdflow::Context& ctx) override {
    const auto f = ctx.get(kFrame);
    const auto now = std::chrono::steady_clock::now();
    const std::uint64_t seq = ctx.header_of(kFrame).seq;
    if (!started_) {
      started_ = true;
      first_ = now;
      first_seq_ = seq;
    }
    const double t_s = std::chrono::duration<double>(now - first_).count();
    const double due_s = static_cast<double>(seq - first_seq_) / rate_hz_;
    {
      std::lock_guard lock(g_lag_mu);
      g_lags.push_back({t_s, (t_s - due_s) * 1e3});
    }
    if (!spin_) {
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(work_ms_));
      return;
    }
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(work_ms_);
    double sum = 0;
    while (std::chrono::steady_clock::now() < end)
      for (int r = 0; r < f->depth.rows; r += 8) sum += f->depth.at<float>(r, r % std::max(1, f->depth.cols));
    sink_ = sink_ + sum;
  }

 private:
  double work_ms_;
  bool spin_;
  double rate_hz_;
  bool started_ = false;
  std::chrono::steady_clock::time_point first_;
  std::uint64_t first_seq_ = 0;
  volatile double sink_ = 0;
};

double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

struct Sample {
  double t_s, rss_mb, lag_ms;
  std::size_t depth;
  std::uint64_t delivered, dropped;
};

/// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 2) return 0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double d = n * sxx - sx * sx;
  return d == 0 ? 0 : (n * sxy - sx * sy) / d;
}

struct Window {
  double rss_mean = 0, lag_mean = 0, lag_max = 0;
  std::size_t depth_max = 0;
  int n = 0;
};

Window window(const std::vector<Sample>& s, double from_s, double to_s) {
  Window w;
  for (const auto& x : s) {
    if (x.t_s < from_s || x.t_s >= to_s) continue;
    w.rss_mean += x.rss_mb;
    w.lag_mean += x.lag_ms;
    w.lag_max = std::max(w.lag_max, x.lag_ms);
    w.depth_max = std::max(w.depth_max, x.depth);
    ++w.n;
  }
  if (w.n > 0) {
    w.rss_mean /= w.n;
    w.lag_mean /= w.n;
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  double minutes = 10, rate = 30, work_ms = 50;
  int width = 640, height = 480, threads = 2;
  std::string policy = "latest", consumer = "spin";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--minutes")
      minutes = std::atof(argv[i + 1]);
    else if (a == "--rate")
      rate = std::atof(argv[i + 1]);
    else if (a == "--work-ms")
      work_ms = std::atof(argv[i + 1]);
    else if (a == "--policy")
      policy = argv[i + 1];
    else if (a == "--consumer")
      consumer = argv[i + 1];
    else if (a == "--width")
      width = std::atoi(argv[i + 1]);
    else if (a == "--height")
      height = std::atoi(argv[i + 1]);
    else if (a == "--threads")
      threads = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (consumer != "spin" && consumer != "sleep") {
    std::fprintf(stderr, "--consumer: expected spin or sleep, got '%s'\n", consumer.c_str());
    return 2;
  }
  const int frames = static_cast<int>(minutes * 60 * rate);
  const std::string yaml =
      "graph: soak\nnodes:\n  camera:\n    type: synthetic_rgbd\n    params: { scene: corridor, frames: " +
      std::to_string(frames) + ", width: " + std::to_string(width) + ", height: " + std::to_string(height) +
      ", color_width: " + std::to_string(width) + ", color_height: " + std::to_string(height) +
      ", rate_hz: " + std::to_string(rate) +
      " }\n  slow:\n    type: soak_slow_consumer\n"
      "    inputs: { frame: { from: camera.frame, policy: " +
      policy + " } }\n    params: { rate_hz: " + std::to_string(rate) +
      ", work_ms: " + std::to_string(work_ms) + ", spin: " + (consumer == "spin" ? "true" : "false") + " }\n";

  rgbdflow::Registry registry;
  registry.add_node<SlowConsumer>("soak_slow_consumer");
  rgbdflow::PluginLoader loader;
  rgbdflow::LoadOptions lo;
  lo.loader = &loader;
  const rgbdflow::GraphDef g = rgbdflow::load_graph_string(yaml, registry, lo, "soak");

  std::vector<Sample> samples;
  std::mutex mu;
  rgbdflow::ExecutorOptions o;
  o.threads = threads;
  o.enable_extensions = false;
  o.metrics_period_s = 1.0;
  o.on_metrics = [&](const rgbdflow::MetricsSnapshot& m) {
    Sample s{m.elapsed_s, rss_mb(), m.lag_ms, 0, 0, 0};
    for (const auto& e : m.edges)
      if (e.to == "slow.frame") {
        s.depth = e.depth;
        s.delivered = e.delivered;
        s.dropped = e.dropped_full;
      }
    std::lock_guard lock(mu);
    samples.push_back(s);
    if (samples.size() % 10 == 0)
      std::printf("t=%6.0f s  rss=%7.1f MB  lag=%7.1f ms  depth=%zu  delivered=%llu  dropped=%llu\n", s.t_s,
                  s.rss_mb, s.lag_ms, s.depth, static_cast<unsigned long long>(s.delivered),
                  static_cast<unsigned long long>(s.dropped));
    std::fflush(stdout);
  };
  std::printf(
      "soak: %.1f min, synthetic corridor %dx%d paced at %.0f Hz (%d frames), consumer %.0f ms/frame (%s), "
      "edge policy %s, %d threads\n",
      minutes, width, height, rate, frames, work_ms, consumer.c_str(), policy.c_str(), threads);
  rgbdflow::Executor ex(g, registry, o);
  const rgbdflow::RunResult r = ex.run();
  if (r.status != rgbdflow::RunStatus::kOk) {
    std::fprintf(stderr, "run failed: %s\n", r.error.c_str());
    return 3;
  }
  std::printf("%s", rgbdflow::summary_table(r.metrics).c_str());

  // Skip the first 10 s (allocator and caches warming up) for the slopes.
  std::vector<double> t, rss, lag;
  for (const auto& s : samples)
    if (s.t_s >= 10) {
      t.push_back(s.t_s / 60.0);
      rss.push_back(s.rss_mb);
      lag.push_back(s.lag_ms);
    }
  const double end_s = samples.empty() ? 0 : samples.back().t_s;
  const double win = std::min(60.0, end_s / 2);
  const Window first = window(samples, 0, win), last = window(samples, end_s - win, end_s + 1);
  std::printf("\n%-22s %12s %12s\n", "", "first window", "last window");
  std::printf("%-22s %12.0f %12.0f\n", "window [s]", win, win);
  std::printf("%-22s %12.1f %12.1f\n", "RSS mean [MB]", first.rss_mean, last.rss_mean);
  std::printf("%-22s %12.1f %12.1f\n", "lag mean [ms]", first.lag_mean, last.lag_mean);
  std::printf("%-22s %12.1f %12.1f\n", "lag max [ms]", first.lag_max, last.lag_max);
  std::printf("%-22s %12zu %12zu\n", "queue depth max", first.depth_max, last.depth_max);
  std::printf("slope after 10 s: RSS %+.3f MB/min, lag %+.2f ms/min (%zu samples)\n", slope(t, rss),
              slope(t, lag), t.size());
  for (const auto& e : r.metrics.edges)
    if (e.to == "slow.frame")
      std::printf(
          "source lag of every frame consumed (%llu): p50 %.1f ms, p99 %.1f ms (target p50 <= 100 ms)\n",
          static_cast<unsigned long long>(e.delivered - e.dropped_full), e.lag_p50_ms, e.lag_p99_ms);

  // Every consumed frame, per minute: no sampling, so no beat against the frame period.
  std::lock_guard lock(g_lag_mu);
  std::printf("\nper minute, every consumed frame (lag after its due time):\n%-8s %8s %10s %10s %10s %12s\n",
              "minute", "frames", "p50 ms", "p99 ms", "max ms", "RSS MB mean");
  const auto pct = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  const double last_s = g_lags.empty() ? 0 : g_lags.back().t_s;
  for (int m = 0; m * 60.0 <= last_s; ++m) {
    std::vector<double> v;
    for (const auto& x : g_lags)
      if (x.t_s >= m * 60.0 && x.t_s < (m + 1) * 60.0) v.push_back(x.lag_ms);
    const Window w = window(samples, m * 60.0, (m + 1) * 60.0);
    std::printf("%-8d %8zu %10.1f %10.1f %10.1f %12.1f\n", m, v.size(), pct(v, 0.5), pct(v, 0.99),
                v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()), w.rss_mean);
  }
  std::vector<double> ft, fl;
  for (const auto& x : g_lags)
    if (x.t_s >= 10) {
      ft.push_back(x.t_s / 60.0);
      fl.push_back(x.lag_ms);
    }
  std::printf("slope of the per-frame lag after 10 s: %+.3f ms/min (%zu frames)\n", slope(ft, fl), ft.size());
  return 0;
}
