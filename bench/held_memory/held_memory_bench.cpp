// Benchmark: peak memory of a graph whose node holds frames back, at a short and a long
// run. `trajectory` keeps each frame until its pose leaves (up to max_lag_frames later;
// with no registration input every frame waits that long), and `vdb_fusion` joins each
// frame with that late pose through a lossless frame queue. Memory must be bounded by
// those two parameters, not by the run length. Each run is a forked child; its peak RSS
// is ru_maxrss from wait4.
//   usage: bench_held_memory [short=40] [long=3000] [width=640]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace {

constexpr const char* kGraph = R"(
graph: held_memory
nodes:
  camera: { type: synthetic_rgbd, params: { scene: corridor, depth_max_m: 3.0, seed: 7 } }
  icp: { type: icp, inputs: { frame: camera.frame }, params: { anchor: ground_truth } }
  trajectory:
    type: trajectory
    align: any
    inputs: { pose: icp.pose, frame: { from: camera.frame, queue: 4 } }
    params: { max_lag_frames: 30 }
  out: { type: trajectory_writer, inputs: { pose: trajectory.pose }, params: { file: trajectory.txt } }
  fuse:
    type: vdb_fusion
    inputs: { frame: { from: camera.frame, queue: 40 }, pose: trajectory.pose }
    params: { voxel_m: 0.04, truncation_m: 0.12, depth_max_m: 3.0, preview_file: "" }
)";

struct Figures {
  double peak_mb = 0;
  double wall_s = 0;
  std::size_t max_high_water = 0;
  std::size_t max_capacity = 0;
  int status = -1;
};

/// Runs the graph with `frames` frames in a child; the child writes its metrics to a pipe.
Figures run(int frames, int width) {
  int fds[2];
  if (pipe(fds) != 0) std::exit(1);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    rgbdflow::Registry registry;
    rgbdflow::PluginLoader plugins;
    rgbdflow::LoadOptions lo;
    lo.loader = &plugins;
    lo.overrides = {"camera.frames=" + std::to_string(frames), "camera.width=" + std::to_string(width),
                    "camera.height=" + std::to_string(width * 3 / 4)};
    const rgbdflow::GraphDef g = rgbdflow::load_graph_string(kGraph, registry, lo);
    rgbdflow::ExecutorOptions eo;
    eo.threads = 2;
    eo.enable_extensions = false;
    eo.output_dir = (std::filesystem::temp_directory_path() / "rgbdflow_held_memory").string();
    rgbdflow::Executor ex(g, registry, eo);
    const rgbdflow::RunResult r = ex.run();
    std::size_t hw = 0, cap = 0;
    for (const auto& e : r.metrics.edges) {
      hw = std::max(hw, e.high_water);
      cap = std::max(cap, e.capacity);
    }
    const std::string line = std::to_string(hw) + " " + std::to_string(cap) + "\n";
    if (write(fds[1], line.data(), line.size()) < 0) _exit(3);
    _exit(r.status == rgbdflow::RunStatus::kOk ? 0 : 2);
  }
  close(fds[1]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  Figures f;
  f.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;
  f.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  char buf[64] = {};
  if (read(fds[0], buf, sizeof buf - 1) > 0) std::sscanf(buf, "%zu %zu", &f.max_high_water, &f.max_capacity);
  close(fds[0]);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  const int short_frames = argc > 1 ? std::atoi(argv[1]) : 40;
  const int long_frames = argc > 2 ? std::atoi(argv[2]) : 3000;
  const int width = argc > 3 ? std::atoi(argv[3]) : 640;
  std::printf("graph: synthetic corridor %dx%d -> icp -> trajectory (holds frames up to 30) -> vdb_fusion\n",
              width, width * 3 / 4);
  std::printf("%8s %12s %10s %18s %8s\n", "frames", "peak RSS MB", "wall s", "max hiwater/cap", "status");
  Figures fs[2];
  const int n[2] = {short_frames, long_frames};
  for (int i = 0; i < 2; ++i) {
    fs[i] = run(n[i], width);
    std::printf("%8d %12.1f %10.1f %14zu/%-3zu %8s\n", n[i], fs[i].peak_mb, fs[i].wall_s,
                fs[i].max_high_water, fs[i].max_capacity, fs[i].status == 0 ? "ok" : "FAILED");
  }
  std::printf("peak RSS ratio long/short: %.2f (frames ratio %.0f)\n", fs[1].peak_mb / fs[0].peak_mb,
              static_cast<double>(n[1]) / n[0]);
  return fs[0].status == 0 && fs[1].status == 0 ? 0 : 1;
}
