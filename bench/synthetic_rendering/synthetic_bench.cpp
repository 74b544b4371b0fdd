// Benchmark of the synthetic RGB-D renderer: frames/s of depth + colour, one thread,
// for room and corridor at 640x480 (target >= 60 frames/s) and for boxes at
// its default D435-like resolutions (1280x720 depth, 1920x1080 colour).
//   usage: synthetic_bench [frames_per_scene=120] [threads=1] [scene=all]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "rgbdflow/synthetic/render.hpp"

using namespace rgbdflow::synth;

namespace {
/// CPU time of the calling thread [s]: the figure that matters on a shared machine.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 120;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
  const std::string only = argc > 3 ? argv[3] : "all";
  constexpr double kTarget = 60.0;
  std::vector<double> setup_ms;
  std::printf("%-9s %-22s %6s %10s %10s %11s %7s %13s\n", "scene", "depth + colour", "frames", "cpu ms/fr",
              "cpu fr/s", "wall fr/s", "target", "cpu/target");
  for (SceneKind kind : {SceneKind::kRoom, SceneKind::kCorridor, SceneKind::kBoxes}) {
    if (only != "all" && only != scene_kind_name(kind)) continue;
    SequenceOptions so;
    so.kind = kind;
    const Sequence seq(so);
    SensorOptions opt = default_sensor(kind);
    opt.threads = threads;
    const double s0 = thread_cpu_s();
    Renderer renderer(opt);  // the first one also builds the shared texture table
    setup_ms.push_back(1e3 * (thread_cpu_s() - s0));
    const int n = kind == SceneKind::kBoxes ? std::max(1, frames / 4) : frames;
    double checksum = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    for (int k = 0; k < n; ++k) {
      const int i = k * seq.frames() / n;  // spread over the whole trajectory
      const Scene scene = seq.scene_at(i);
      const RenderedFrame f = renderer.render(scene, seq.T_world_camera(i), static_cast<std::uint64_t>(i));
      checksum += f.depth.at<float>(f.depth.rows / 2, f.depth.cols / 2) + f.color.at<cv::Vec3b>(0, 0)[0];
    }
    const double cpu = thread_cpu_s() - c0;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char res[64];
    std::snprintf(res, sizeof res, "%dx%d + %dx%d", opt.depth_camera.width, opt.depth_camera.height,
                  opt.color_camera.width, opt.color_camera.height);
    std::printf("%-9s %-22s %6d %10.2f %10.1f %11.1f %7.0f %13.2f\n", scene_kind_name(kind), res, n,
                1e3 * cpu / n, n / cpu, n / s, kTarget, n / cpu / kTarget);
    if (checksum == 12345.678) std::printf("\n");  // keeps the work observable
  }
  std::printf("renderer setup (cpu ms, the first builds the shared texture table):");
  for (double ms : setup_ms) std::printf(" %.1f", ms);
  std::printf("\n");
  std::printf(
      "threads: %d (renderer option 'threads'); per frame: scene update, both rasterisations, shading,\n"
      "sensor model. cpu = CPU time of this thread (wall time is inflated on a shared machine)\n",
      threads);
  return 0;
}
