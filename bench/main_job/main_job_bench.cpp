// End-to-end benchmark of the main job (examples/enhanced_rgbd_mapping.yaml on the synthetic
// corridor, examples/enhanced_rgbd_mapping_tum.yaml on a recording), in-process
// with the real plugins, one forked child per input so that peak memory and CPU time are
// the run's own. Per input it prints, from the same run:
//   frames/s        source frames / wall time from the first source step to the end
//   CPU ms/frame    the child's user+system CPU time / frames (all threads)
//   latency         source emission of frame k -> release of trajectory.pose k [ms], p50/p99
//   peak RSS        ru_maxrss of the child
//   ATE RMSE        streaming (trajectory.pose), final (trajectory.final_pose) and
//                   depth-only (icp.pose) vs ground truth (gt.pose), rigid alignment [mm]
//   registration    per-axis mean |error| of besl's last iteration of the last registration [mm]
// and, per node, its CPU time per frame (the calling thread's CLOCK_THREAD_CPUTIME_ID
// around process() and flush(), summed over parallel instances, / source frames: what
// adds up on a shared machine; work a node hands to TBB helper threads is not in it but
// in "other", the child's CPU time less the nodes') and its wall time inside process()
// per frame (busy time / source frames; on a loaded machine it includes time the thread
// waited for a core), so a speed-up that costs accuracy, or work that moved elsewhere,
// shows in the same table.
//
//   bench_main_job [--graph FILE] [--graph-tum FILE] [--input synthetic|DIR]... [--threads N]
//                  [--retain-freed-mb N] [--set node.param=value]...
// Inputs default to the synthetic corridor and ../shared/data/kitchen-300 (or
// $RGBDFLOW_TEST_DATA/kitchen-300) when present; a DIR runs the --graph-tum graph with
// RGBDFLOW_TUM set to that folder (`--graph-tum swap`: the --graph graph with `camera`
// replaced by a tum_rgbd source reading it, the sensor's whole depth range).
#include <sys/resource.h>
#include <time.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

using namespace rgbdflow;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

struct Args {
  std::string graph;      ///< the synthetic input's graph
  std::string graph_tum;  ///< a recording's graph, its folder given by RGBDFLOW_TUM
  std::vector<std::string> inputs;
  std::vector<std::string> overrides;
  int threads = 2;
  long retain_freed_mb = -1;  ///< ExecutorOptions::retain_freed_mb; -1: its default
};

struct Taps {
  std::mutex m;
  std::map<std::uint64_t, Clock::time_point> emitted, posed;
  std::vector<eval::TimedPose> gt, est, final_est, icp;
  Registration last_registration;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

double ate_mm(const std::vector<eval::TimedPose>& gt, const std::vector<eval::TimedPose>& est) {
  if (gt.empty() || est.empty()) return -1;
  const eval::AteResult r = eval::evaluate_ate(gt, est);
  return r.ok ? r.stats.rmse * 1e3 : -1;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// CPU seconds per node instance name, summed over its parallel instances.
struct NodeCpu {
  std::mutex m;
  std::map<std::string, double> seconds;
  void add(const std::string& node, double s) {
    std::lock_guard lk(m);
    seconds[node] += s;
  }
};

/// A node whose process() and flush() are timed on the calling thread's CPU clock.
class CpuTimed : public Node {
 public:
  CpuTimed(std::unique_ptr<Node> inner, std::string name, NodeCpu& cpu)
      : inner_(std::move(inner)), name_(std::move(name)), cpu_(cpu) {}
  void process(Context& ctx) override {
    timed([&] { inner_->process(ctx); });
  }
  void flush(Context& ctx) override {
    timed([&] { inner_->flush(ctx); });
  }

 private:
  template <class F>
  void timed(F&& f) {
    const double t0 = thread_cpu_s();
    try {
      f();
    } catch (...) {
      cpu_.add(name_, thread_cpu_s() - t0);
      throw;
    }
    cpu_.add(name_, thread_cpu_s() - t0);
  }
  std::unique_ptr<Node> inner_;
  std::string name_;
  NodeCpu& cpu_;
};

/// Every node type of `from` again, each instance wrapped in CpuTimed.
void add_timed_types(const Registry& from, Registry& to, NodeCpu& cpu) {
  for (const std::string& name : from.names()) {
    NodeType t = *from.find(name);
    t.create = [inner = t.create, &cpu](const NodeConfig& c) -> std::unique_ptr<Node> {
      return std::make_unique<CpuTimed>(inner(c), c.name, cpu);
    };
    to.add(std::move(t));
  }
}

/// The graph of one input: the synthetic graph as written, or the TUM graph reading the
/// folder through RGBDFLOW_TUM (set here, in the input's own child process), as a user runs
/// their own recording. `--graph-tum swap`: the synthetic graph with `camera` replaced by a
/// tum_rgbd source reading the folder (the sensor's whole depth range).
GraphDef load_for(const Args& a, const std::string& input, Registry& registry, const LoadOptions& lo) {
  if (input == "synthetic") return load_graph_file(a.graph, registry, lo);
  if (a.graph_tum == "swap") {
    // Loaded as written first (without the --set values, which are for the swapped
    // camera): its errors name the file, line and column; the swapped text below is
    // yaml-cpp's re-emission, with other line numbers.
    LoadOptions as_written = lo;
    as_written.overrides.clear();
    load_graph_file(a.graph, registry, as_written);
    YAML::Node root = YAML::LoadFile(a.graph);
    YAML::Node cam;
    cam["type"] = "tum_rgbd";
    cam["params"]["path"] = input;
    root["nodes"]["camera"] = cam;
    YAML::Emitter out;
    out << root;
    return load_graph_string(out.c_str(), registry, lo, a.graph);
  }
  ::setenv("RGBDFLOW_TUM", input.c_str(), 1);
  return load_graph_file(a.graph_tum, registry, lo);
}

/// Runs one input (in the child) and writes "key value" lines to `fd`.
int run_child(const Args& a, const std::string& input, int fd) {
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  lo.overrides = a.overrides;
  const GraphDef g = load_for(a, input, registry, lo);
  Registry timed;
  NodeCpu cpu;
  add_timed_types(registry, timed, cpu);
  Taps t;
  ExecutorOptions eo;
  eo.threads = a.threads;
  if (a.retain_freed_mb >= 0) eo.retain_freed_mb = static_cast<std::size_t>(a.retain_freed_mb);
  eo.enable_extensions = false;
  eo.output_dir = (fs::temp_directory_path() / "rgbdflow_main_job_bench").string();
  fs::create_directories(eo.output_dir);
  auto pose_tap = [&t](std::vector<eval::TimedPose> Taps::*list, bool posed) {
    return [&t, list, posed](const Packet& p) {
      const auto pose = std::static_pointer_cast<const PoseStamped>(p.data());
      std::lock_guard lk(t.m);
      if (posed) t.posed.emplace(p.header().seq, Clock::now());
      if (pose->valid) (t.*list).push_back({pose->stamp_s, pose->T_world_camera});
    };
  };
  eo.taps.emplace_back("camera.frame", [&t](const Packet& p) {
    std::lock_guard lk(t.m);
    t.emitted.emplace(p.header().seq, Clock::now());
  });
  eo.taps.emplace_back("trajectory.pose", pose_tap(&Taps::est, true));
  eo.taps.emplace_back("trajectory.final_pose", pose_tap(&Taps::final_est, false));
  eo.taps.emplace_back("icp.pose", pose_tap(&Taps::icp, false));
  eo.taps.emplace_back("gt.pose", pose_tap(&Taps::gt, false));
  eo.taps.emplace_back("besl.registration", [&t](const Packet& p) {
    const auto r = std::static_pointer_cast<const Registration>(p.data());
    std::lock_guard lk(t.m);
    if (r->valid && !r->iterations.empty()) t.last_registration = *r;
  });
  Executor ex(g, timed, eo);
  const RunResult r = ex.run();
  std::ostringstream o;
  o << "status " << (r.status == RunStatus::kOk ? "ok" : "failed") << "\n";
  if (r.status != RunStatus::kOk) o << "error " << r.error.substr(0, r.error.find('\n')) << "\n";
  o << "frames " << t.emitted.size() << "\n";
  o << "wall_s " << r.metrics.elapsed_s << "\n";
  std::vector<double> lat;
  for (const auto& [seq, when] : t.posed)
    if (const auto e = t.emitted.find(seq); e != t.emitted.end())
      lat.push_back(std::chrono::duration<double, std::milli>(when - e->second).count());
  o << "lat_p50_ms " << quantile(lat, 0.5) << "\nlat_p99_ms " << quantile(lat, 0.99) << "\n";
  o << "ate_stream_mm " << ate_mm(t.gt, t.est) << "\nate_final_mm " << ate_mm(t.gt, t.final_est) << "\n";
  o << "ate_icp_mm " << ate_mm(t.gt, t.icp) << "\n";
  if (!t.last_registration.iterations.empty()) {
    const Eigen::Vector3d e = t.last_registration.iterations.back().mean_abs_error_m * 1e3;
    char reg[64];
    std::snprintf(reg, sizeof reg, "%.1f / %.1f / %.1f", e.x(), e.y(), e.z());
    o << "reg_mm " << reg << "\n";
  }
  const double frames = std::max<double>(1, static_cast<double>(t.emitted.size()));
  for (const auto& n : r.metrics.nodes)
    o << "node " << n.name << " " << n.busy_s * 1e3 / frames << " " << n.proc_p50_ms << " "
      << cpu.seconds[n.name] * 1e3 / frames << "\n";
  const std::string s = o.str();
  if (write(fd, s.data(), s.size()) < 0) return 3;
  return r.status == RunStatus::kOk ? 0 : 2;
}

struct Result {
  std::map<std::string, std::string> kv;
  std::vector<std::tuple<std::string, double, double, double>> nodes;  // name, busy ms/f, p50 ms, CPU ms/f
  double peak_mb = 0, cpu_s = 0;
};

Result run(const Args& a, const std::string& input) {
  int fds[2];
  if (pipe(fds) != 0) std::exit(1);
  std::fflush(stdout);  // else the child (whose nodes print and flush) repeats what is buffered
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    int rc = 4;
    try {
      rc = run_child(a, input, fds[1]);
    } catch (const std::exception& e) {
      const std::string s = std::string("status failed\nerror ") + e.what() + "\n";
      if (write(fds[1], s.data(), s.size()) < 0) rc = 3;
    }
    _exit(rc);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  Result res;
  res.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  res.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "node") {
      std::string name;
      double busy = 0, p50 = 0, cpu = 0;
      l >> name >> busy >> p50 >> cpu;
      res.nodes.emplace_back(name, busy, p50, cpu);
    } else {
      std::string rest;
      std::getline(l >> std::ws, rest);
      res.kv[key] = rest;
    }
  }
  return res;
}

double num(const Result& r, const std::string& key) {
  const auto it = r.kv.find(key);
  return it == r.kv.end() ? 0 : std::atof(it->second.c_str());
}

std::string mm(double v) {
  char b[32];
  if (v < 0) return "-";
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string examples = std::string(src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT) + "/examples/";
  a.graph = examples + "enhanced_rgbd_mapping.yaml";
  a.graph_tum = examples + "enhanced_rgbd_mapping_tum.yaml";
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool more = i + 1 < argc;
    if (k == "--graph" && more)
      a.graph = argv[++i];
    else if (k == "--graph-tum" && more)
      a.graph_tum = argv[++i];
    else if (k == "--input" && more)
      a.inputs.emplace_back(argv[++i]);
    else if (k == "--threads" && more)
      a.threads = std::atoi(argv[++i]);
    else if (k == "--retain-freed-mb" && more)
      a.retain_freed_mb = std::atol(argv[++i]);
    else if (k == "--set" && more)
      a.overrides.emplace_back(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: bench_main_job [--graph FILE] [--graph-tum FILE] [--input synthetic|DIR]... "
                   "[--threads N] "
                   "[--retain-freed-mb N] "
                   "[--set k=v]...\n");
      return 1;
    }
  }
  if (a.inputs.empty()) {
    a.inputs.emplace_back("synthetic");
    const char* data = std::getenv("RGBDFLOW_TEST_DATA");
    const fs::path k300 = fs::path(data ? data : "../shared/data") / "kitchen-300";
    if (fs::exists(k300)) a.inputs.push_back(k300.string());
  }
  std::printf("main job: %s (synthetic), %s (recordings), %d workers\n\n", a.graph.c_str(),
              a.graph_tum.c_str(), a.threads);
  std::printf("%-28s %6s %7s %8s %9s %15s %8s %22s %16s\n", "input", "frames", "wall s", "frames/s",
              "CPU ms/f", "lat p50/p99 ms", "RSS MB", "ATE stream/final/icp", "reg X/Y/Z mm");
  std::vector<Result> results;
  for (const auto& input : a.inputs) {
    Result r = run(a, input);
    if (r.kv["status"] != "ok") {  // no figures to print: the reason only
      std::printf("%-28s FAILED: %s\n", fs::path(input).filename().string().c_str(), r.kv["error"].c_str());
      results.push_back(std::move(r));
      continue;
    }
    const double frames = std::max(1.0, num(r, "frames"));
    char lat[32];
    std::snprintf(lat, sizeof lat, "%.0f / %.0f", num(r, "lat_p50_ms"), num(r, "lat_p99_ms"));
    const std::string ate =
        mm(num(r, "ate_stream_mm")) + " / " + mm(num(r, "ate_final_mm")) + " / " + mm(num(r, "ate_icp_mm"));
    std::printf("%-28s %6.0f %7.1f %8.2f %9.1f %15s %8.0f %22s %16s\n",
                fs::path(input).filename().string().c_str(), frames, num(r, "wall_s"),
                frames / num(r, "wall_s"), r.cpu_s * 1e3 / frames, lat, r.peak_mb, ate.c_str(),
                r.kv.count("reg_mm") ? r.kv["reg_mm"].c_str() : "-");
    results.push_back(std::move(r));
  }
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].kv["status"] != "ok") continue;
    auto nodes = results[i].nodes;
    std::sort(nodes.begin(), nodes.end(),
              [](const auto& x, const auto& y) { return std::get<3>(x) > std::get<3>(y); });
    const double frames = std::max(1.0, num(results[i], "frames"));
    std::printf("\nper node and source frame, %s:\n", fs::path(a.inputs[i]).filename().string().c_str());
    std::printf("  %-16s %12s %14s %12s\n", "node", "CPU ms/f", "wall ms/f", "wall p50 ms");
    double sum = 0;
    for (const auto& [name, busy, p50, cpu] : nodes) {
      sum += cpu;
      if (busy >= 0.05 || cpu >= 0.05)
        std::printf("  %-16s %12.2f %14.2f %12.2f\n", name.c_str(), cpu, busy, p50);
    }
    std::printf("  %-16s %12.2f   (the child's CPU less the nodes': framework, TBB helper threads)\n",
                "other", results[i].cpu_s * 1e3 / frames - sum);
  }
  for (const auto& r : results)
    if (r.kv.at("status") != "ok") return 1;
  return 0;
}
