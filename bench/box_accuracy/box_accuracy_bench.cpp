// Accuracy benchmark of box dimensioning (box_measure algorithm) on the synthetic
// production line (synthetic_rgbd `boxes` scene, D435-like 1280x720 depth, 1920x1080
// colour): per camera height, N boxes of random known size, each measured from K
// still depth frames (averaged, as the node does) and the last colour frame.
// Prints RMS and worst-case error of length, width, height, depth-only and
// colour-refined, next to the targets (colour RMS <= 1 mm, depth-only <= 2 mm at
// 300 mm, worst case < 5 mm).
//
//   box_accuracy_bench [--boxes 50] [--frames 8] [--heights 0.3,1.0] [--seed 1] [--fatten-px 2] [--verbose]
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

#include "rgbdflow/box/box_measure.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rs = rgbdflow::synth;
namespace bx = rgbdflow::box;

namespace {

rgbdflow::PinholeCamera cam(const rgbdflow::PinholeCamera& c) {
  return {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
}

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

/// D435-like artefacts the renderer does not model: spatially correlated depth noise
/// (stereo matching window, correlation ~1.5 px, sigma(z) of the sensor model) and
/// edge fattening (a pixel within fatten_px of a surface >= 1 cm nearer takes that
/// depth with p = 0.5, i.e. the foreground grows by about fatten_px / 2 per side); colour: optics blur 0.6 px
/// + 2 DN noise.
void add_artefacts(cv::Mat& depth, cv::Mat& color, const rs::SensorOptions& so, std::uint64_t frame,
                   int fatten_px) {
  cv::RNG rng(0x5EEDull + frame);
  cv::Mat w(depth.size(), CV_32F);
  rng.fill(w, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(w, w, {0, 0}, 1.5);
  cv::Scalar mean, sd;
  cv::meanStdDev(w, mean, sd);
  w /= sd[0];
  cv::Mat big = depth.clone();
  big.setTo(100.0f, depth <= 0);
  cv::Mat nearest;
  cv::erode(big, nearest, cv::getStructuringElement(cv::MORPH_RECT, {2 * fatten_px + 1, 2 * fatten_px + 1}));
  // Fattening is the same in every frame (a property of the stereo matcher at that
  // edge), so averaging still frames does not remove it.
  cv::Mat coin(depth.size(), CV_32F);
  cv::RNG(0xFA77ull).fill(coin, cv::RNG::UNIFORM, 0, 1);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      float& z = depth.at<float>(v, u);
      const float zn = nearest.at<float>(v, u);
      if (zn < 50 && zn < z - 0.01f && coin.at<float>(v, u) < 0.5f) z = zn;
      if (z > 0) z += static_cast<float>((so.noise_c0_m + so.noise_c2 * z * z) * w.at<float>(v, u));
    }
  cv::GaussianBlur(color, color, {0, 0}, 0.6);
  cv::Mat n(color.size(), CV_16SC3);
  rng.fill(n, cv::RNG::NORMAL, 0, 2);
  cv::Mat c16;
  color.convertTo(c16, CV_16SC3);
  c16 += n;
  c16.convertTo(color, CV_8UC3);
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
  int boxes = 50, frames = 8, fatten_px = 2;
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
  std::printf(
      "box_accuracy_bench: %d boxes per height, %d averaged still depth frames, seed %llu, d435-like "
      "edge fattening %d px\n",
      boxes, frames, static_cast<unsigned long long>(seed), fatten_px);
  std::printf("%-7s %-10s %-11s %8s %8s %8s %8s %9s %9s %6s %7s\n", "height", "sensor", "estimate", "RMS_L",
              "RMS_W", "RMS_H", "RMS_all", "worst", "mean_sig", "ok", "target");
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
    const rgbdflow::PinholeCamera dc = cam(sensor.depth_camera), cc = cam(sensor.color_camera);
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
    struct Mode {
      const char* name = "";
      bool artefacts = false;
      Stats depth[4], colour[4];  // L, W, H, all
      double sig_depth = 0, sig_colour = 0;
      int ok = 0, refined = 0;
      std::map<std::string, int> statuses;
    };
    Mode modes[2];
    modes[0].name = "ideal";
    modes[0].artefacts = false;
    modes[1].name = "d435-like";
    modes[1].artefacts = true;
    const int cycle = seq.box_cycle_frames();
    for (int b = 0; b < boxes; ++b) {
      const int first = b * cycle + so.box_empty_frames + so.box_move_frames;
      std::vector<rs::RenderedFrame> fr;
      for (int k = 0; k < frames; ++k)
        fr.push_back(r.render(seq.scene_at(first + k), seq.T_world_camera(first + k),
                              static_cast<std::uint64_t>(first + k)));
      const Eigen::Vector3d t = seq.boxes_at(first).at(0).size_m;  // length >= width, height
      for (Mode& md : modes) {
        std::vector<cv::Mat> d;
        cv::Mat color;
        for (int k = 0; k < frames; ++k) {
          cv::Mat dk = fr[static_cast<std::size_t>(k)].depth.clone();
          color = fr[static_cast<std::size_t>(k)].color.clone();
          if (md.artefacts)
            add_artefacts(dk, color, sensor, static_cast<std::uint64_t>(first + k), fatten_px);
          d.push_back(dk);
        }
        const bx::Measurement m =
            bx::measure_box(average(d), color, dc, cc, sensor.T_color_depth, platform, o);
        ++md.statuses[bx::status_name(m.status)];
        if (m.status != bx::Status::kOk) {
          if (verbose)
            std::printf("  %s box %d: %s (%s)\n", md.name, b, bx::status_name(m.status), m.detail.c_str());
          continue;
        }
        ++md.ok;
        const Eigen::Vector3d ed = (m.depth_dims_m - t) * 1e3, ec = (m.dims_m - t) * 1e3;
        for (int i = 0; i < 3; ++i) {
          md.depth[i].add(ed[i]);
          md.depth[3].add(ed[i]);
          md.colour[i].add(ec[i]);
          md.colour[3].add(ec[i]);
        }
        md.sig_depth += m.depth_sigma_m.head<2>().mean() * 1e3;
        md.sig_colour += m.sigma_m.head<2>().mean() * 1e3;
        if (m.colour_refined) ++md.refined;
        if (verbose)
          std::printf(
              "  %s box %2d true %6.1f %6.1f %6.1f | depth %+6.2f %+6.2f %+6.2f | colour%s %+6.2f %+6.2f "
              "%+6.2f  %s\n",
              md.name, b, t.x() * 1e3, t.y() * 1e3, t.z() * 1e3, ed.x(), ed.y(), ed.z(),
              m.colour_refined ? " " : "*", ec.x(), ec.y(), ec.z(), m.detail.c_str());
      }
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool at300 = std::abs(h - 0.3) < 1e-6;
    for (Mode& md : modes) {
      auto row = [&](const char* kind, const Stats* st, double sig, double target_rms) {
        const bool met = st[3].n > 0 && st[3].rms() <= target_rms && st[3].worst < 5.0 && md.ok == boxes;
        if (target_rms > 0 && !met) all_met = false;
        const char* target =
            target_rms > 0 ? (met ? "met" : "MISSED") : (st[3].worst < 5.0 ? "wc<5" : "wc>=5");
        std::printf("%5.0fmm %-10s %-11s %8.3f %8.3f %8.3f %8.3f %9.3f %9.3f %3d/%-3d %7s\n", h * 1e3,
                    md.name, kind, st[0].rms(), st[1].rms(), st[2].rms(), st[3].rms(), st[3].worst,
                    md.ok ? sig / md.ok : 0.0, md.ok, boxes, target);
      };
      row("depth-only", md.depth, md.sig_depth, at300 ? 2.0 : 0.0);
      row("colour", md.colour, md.sig_colour, at300 ? 1.0 : 0.0);
      std::printf("        %s: colour-refined %d/%d; statuses:", md.name, md.refined, md.ok);
      for (const auto& [k, v] : md.statuses) std::printf(" %s=%d", k.c_str(), v);
      std::printf("\n");
    }
    std::printf("        %.0f mm: %.1f s\n", h * 1e3, secs);
  }
  std::printf(
      "errors in mm (measured - true); RMS_all over L, W, H; worst = max |error| over L, W, H; "
      "mean_sig = mean reported 1-sigma of L, W\n");
  std::printf(
      "ideal: the renderer's sensor model as is (iid noise, exact edges); d435-like: plus correlated "
      "noise, edge fattening, colour blur + noise (see add_artefacts)\n");
  std::printf("targets at 300 mm: colour RMS <= 1 mm, depth-only RMS <= 2 mm, worst < 5 mm: %s\n",
              all_met ? "all met" : "NOT all met");
  return 0;
}
