// Accuracy benchmark of box dimensioning (box_measure algorithm) on the synthetic
// production line (synthetic_rgbd `boxes` scene, D435-like 1280x720 depth, 1920x1080
// colour): per camera height, N boxes of random known size, each measured from K
// still depth frames (averaged, as the node does) and the last colour frame.
// Prints RMS and worst-case error of length, width, height, depth-only and
// colour-refined, next to the targets (colour RMS <= 1 mm, depth-only <= 2 mm at
// 300 mm, worst case < 5 mm).
//
//   box_accuracy_bench [--boxes 50] [--frames 8] [--heights 0.3,1.0] [--seed 1] [--verbose]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "box_measure.hpp"
#include "synthetic_render.hpp"

namespace rs = rgbdflow::synth;
namespace bx = rgbdflow::box;

namespace {

bx::Camera cam(const rs::Camera& c) { return {c.width, c.height, c.fx, c.fy, c.cx, c.cy}; }

cv::Mat average(const std::vector<cv::Mat>& depths) {
  cv::Mat sum = cv::Mat::zeros(depths[0].size(), CV_64F), cnt = cv::Mat::zeros(depths[0].size(), CV_64F);
  for (const auto& d : depths) {
    const cv::Mat valid = d > 0;
    cv::accumulate(d, sum, valid);
    cv::accumulate(cv::Mat::ones(d.size(), CV_64F), cnt, valid);
  }
  cv::Mat avg;
  cv::divide(sum, cv::max(cnt, 1.0), avg);
  avg.convertTo(avg, CV_32F);
  return avg;
}

struct Stats {
  double ss = 0, worst = 0;
  int n = 0;
  void add(double e) {
    ss += e * e;
    worst = std::max(worst, std::abs(e));
    ++n;
  }
  [[nodiscard]] double rms() const { return n ? std::sqrt(ss / n) : 0; }
};

}  // namespace

int main(int argc, char** argv) {
  int boxes = 50, frames = 8;
  std::uint64_t seed = 1;
  bool verbose = false;
  std::vector<double> heights = {0.3, 1.0};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--boxes")
      boxes = std::atoi(next().c_str());
    else if (a == "--frames")
      frames = std::atoi(next().c_str());
    else if (a == "--seed")
      seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--heights") {
      heights.clear();
      std::stringstream ss(next());
      for (std::string t; std::getline(ss, t, ',');) heights.push_back(std::atof(t.c_str()));
    } else {
      std::fprintf(stderr, "usage: %s [--boxes N] [--frames K] [--heights a,b] [--seed S] [--verbose]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf("box_accuracy_bench: %d boxes per height, %d averaged still depth frames, seed %llu\n", boxes,
              frames, static_cast<unsigned long long>(seed));
  std::printf("%-7s %-12s %8s %8s %8s %8s %9s %9s %6s %7s\n", "height", "mode", "RMS_L", "RMS_W", "RMS_H",
              "RMS_all", "worst", "mean_sig", "ok", "target");
  bool all_met = true;
  for (double h : heights) {
    const auto t0 = std::chrono::steady_clock::now();
    rs::SequenceOptions so;
    so.kind = rs::SceneKind::kBoxes;
    so.seed = seed;
    so.camera_height_m = h;
    so.frames = boxes * 60;
    rs::Sequence seq(so);
    rs::SensorOptions sensor = rs::default_sensor(rs::SceneKind::kBoxes);
    sensor.seed = seed;
    rs::Renderer r(sensor);
    const bx::Camera dc = cam(sensor.depth_camera), cc = cam(sensor.color_camera);
    bx::Options o;
    std::vector<cv::Mat> bg;
    for (int i = 0; i < o.background_frames; ++i)
      bg.push_back(r.render(seq.scene_at(i), seq.T_world_camera(i), static_cast<std::uint64_t>(i)).depth);
    const bx::PlaneFit platform = bx::fit_platform(average(bg), dc, o);
    if (!platform.ok) {
      std::printf("%.2f m: no platform found (share %.2f)\n", h, platform.inlier_share);
      all_met = false;
      continue;
    }
    Stats depth[4], colour[4];  // L, W, H, all
    double sig_depth = 0, sig_colour = 0;
    int ok = 0, refined = 0;
    std::map<std::string, int> statuses;
    const int cycle = seq.box_cycle_frames();
    for (int b = 0; b < boxes; ++b) {
      const int first = b * cycle + so.box_empty_frames + so.box_move_frames;
      std::vector<cv::Mat> d;
      cv::Mat color;
      for (int k = 0; k < frames; ++k) {
        auto f = r.render(seq.scene_at(first + k), seq.T_world_camera(first + k),
                          static_cast<std::uint64_t>(first + k));
        d.push_back(f.depth);
        color = f.color;
      }
      const auto truth = seq.boxes_at(first);
      const Eigen::Vector3d t = truth.at(0).size_m;  // length >= width, height
      const bx::Measurement m = bx::measure_box(average(d), color, dc, cc, sensor.T_color_depth, platform, o);
      ++statuses[bx::status_name(m.status)];
      if (m.status != bx::Status::kOk) {
        if (verbose) std::printf("  box %d: %s (%s)\n", b, bx::status_name(m.status), m.detail.c_str());
        continue;
      }
      ++ok;
      const Eigen::Vector3d ed = (m.depth_dims_m - t) * 1e3, ec = (m.dims_m - t) * 1e3;
      if (verbose)
        std::printf(
            "  raw depth %.5f %.5f %.5f colour %.5f %.5f true %.5f %.5f fill %.3f ratio %.3f edge_rms %.2f "
            "px\n",
            m.depth_dims_m.x(), m.depth_dims_m.y(), m.depth_dims_m.z(), m.dims_m.x(), m.dims_m.y(), t.x(),
            t.y(), m.fill, m.rect_ratio, m.edge_rms_px);
      for (int i = 0; i < 3; ++i) {
        depth[i].add(ed[i]);
        depth[3].add(ed[i]);
        colour[i].add(ec[i]);
        colour[3].add(ec[i]);
      }
      sig_depth += m.depth_sigma_m.head<2>().mean() * 1e3;
      sig_colour += m.sigma_m.head<2>().mean() * 1e3;
      if (m.colour_refined) ++refined;
      if (verbose)
        std::printf(
            "  box %2d true %6.1f %6.1f %6.1f | depth %+6.2f %+6.2f %+6.2f | colour%s %+6.2f %+6.2f %+6.2f  "
            "%s\n",
            b, t.x() * 1e3, t.y() * 1e3, t.z() * 1e3, ed.x(), ed.y(), ed.z(), m.colour_refined ? " " : "*",
            ec.x(), ec.y(), ec.z(), m.detail.c_str());
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool at300 = std::abs(h - 0.3) < 1e-6;
    auto row = [&](const char* mode, const Stats* s, double sig, double target_rms) {
      const bool met = s[3].n > 0 && s[3].rms() <= target_rms && s[3].worst < 5.0 && ok == boxes;
      if (target_rms > 0 && !met) all_met = false;
      char target[32];
      if (target_rms > 0)
        std::snprintf(target, sizeof target, "%s", met ? "met" : "MISSED");
      else
        std::snprintf(target, sizeof target, "%s", s[3].worst < 5.0 ? "wc<5" : "wc>=5");
      std::printf("%5.0fmm %-12s %8.3f %8.3f %8.3f %8.3f %9.3f %9.3f %3d/%-3d %7s\n", h * 1e3, mode,
                  s[0].rms(), s[1].rms(), s[2].rms(), s[3].rms(), s[3].worst, ok ? sig / ok : 0.0, ok, boxes,
                  target);
    };
    row("depth-only", depth, sig_depth, at300 ? 2.0 : 0.0);
    row("colour", colour, sig_colour, at300 ? 1.0 : 0.0);
    std::printf("        colour-refined %d/%d; statuses:", refined, ok);
    for (const auto& [k, v] : statuses) std::printf(" %s=%d", k.c_str(), v);
    std::printf("; %.1f s\n", secs);
  }
  std::printf(
      "errors in mm (measured - true); RMS_all over L, W, H; worst = max |error| over L, W, H; "
      "mean_sig = mean reported 1-sigma of L, W\n");
  std::printf("targets at 300 mm: colour RMS <= 1 mm, depth-only RMS <= 2 mm, worst < 5 mm: %s\n",
              all_met ? "all met" : "NOT all met");
  return 0;
}
