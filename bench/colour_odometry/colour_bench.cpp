// Colour-motion benchmark: accuracy of sift -> matcher -> five_point (the real plugins,
// through rgbdflow::Harness) per keyframe pair against ground truth on the synthetic
// room and corridor and on kitchen-50; speed of SIFT, matching (FLANN vs brute force),
// RANSAC and LM; node overhead against the same OpenCV calls in a loop; and the
// throughput of `parallel: 2` against `parallel: 1` for sift in the executor.
//
//   colour_bench [--frames N] [--data DIR] [--no-parallel] [--cv-threads N] [--kitchen-f F]
//                [--parallel-reps R] [--kitchen-register] [--parallel-only]
// (--kitchen-f: an extra kitchen-50 row with the colour focal length set to F px, to
// measure the sensitivity to the intrinsics; --frames also sets the frames of the
// parallel throughput run; --parallel-reps: best of R runs per configuration, default 2;
// --kitchen-register: re-measure kKitchenColour by depth-edge/colour-edge alignment, ~1 min;
// --parallel-only: only the sift node overhead and the parallel: 1 / 2 throughput, ~30 s)
//
// kitchen-50's camera.yaml holds the DEPTH camera's nominal intrinsics (585 px) for both
// cameras; 7-Scenes colour is not registered to depth. The rows "measured colour
// calibration" use kKitchenColour: colour intrinsics and depth->colour offset measured on
// kitchen-50 by aligning depth discontinuities with colour edges (see docs/benchmarks.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/features/matching.hpp"
#include "rgbdflow/sfm/five_point.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace {

using namespace rgbdflow;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// CPU time of the whole process (all threads, incl. OpenCV's) [ms]: robust to other
// processes competing for the cores, unlike wall time.
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}
double direction_error_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (a.norm() == 0 || b.norm() == 0) return 180.0;
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

Header header_of(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'333'333;
  h.frame_id = "camera";
  return h;
}

// ---------------------------------------------------------------------------------
// Data

std::vector<std::shared_ptr<const RgbdFrame>> synthetic_frames(const std::string& scene, int n) {
  using namespace rgbdflow::synth;
  SequenceOptions so;
  so.kind = parse_scene_kind(scene);
  const Sequence seq(so);
  const SensorOptions opt = default_sensor(so.kind);
  Renderer renderer(opt);
  std::vector<std::shared_ptr<const RgbdFrame>> out;
  for (int i = 0; i < std::min(n, seq.frames()); ++i) {
    const Eigen::Isometry3d T = seq.T_world_camera(i);
    RenderedFrame r = renderer.render(seq.scene_at(i), T, static_cast<std::uint64_t>(i));
    auto f = std::make_shared<RgbdFrame>();
    f->color = r.color;
    f->depth = r.depth;
    f->color_camera = opt.color_camera;
    f->depth_camera = opt.depth_camera;
    f->T_color_depth = opt.T_color_depth;
    f->T_world_camera_gt = T;
    f->index = static_cast<std::uint64_t>(i);
    f->stamp_s = i / 30.0;
    f->source = "synthetic:" + scene;
    out.push_back(std::move(f));
  }
  return out;
}

/// Colour camera of kitchen-50 measured by depth-edge/colour-edge alignment over 25
/// frames (best score 2x the nominal one): f 525-532 px, principal point (319, 240),
/// colour centre 2 cm to the +x side of the depth camera.
struct KitchenColour {
  double f = 528, cx = 319, cy = 240;
  double tx_m = -0.02, ty_m = 0, tz_m = 0;  ///< translation of T_color_depth [m]
};
constexpr KitchenColour kKitchenColour{};

std::vector<std::shared_ptr<const RgbdFrame>> kitchen_frames(const std::string& dir, double colour_f = 0,
                                                             const KitchenColour* colour = nullptr) {
  std::vector<std::shared_ptr<const RgbdFrame>> out;
  std::ifstream cam(dir + "/camera.yaml"), gt(dir + "/groundtruth.txt"), rgb(dir + "/rgb.txt"),
      dep(dir + "/depth.txt");
  if (!cam || !gt || !rgb || !dep) return out;
  std::map<std::string, double> c;
  for (std::string line; std::getline(cam, line);) {
    const auto colon = line.find(':');
    if (line.empty() || line[0] == '#' || colon == std::string::npos) continue;
    c[line.substr(0, colon)] = std::atof(line.c_str() + colon + 1);
  }
  const PinholeCamera K{
      static_cast<int>(c["width"]), static_cast<int>(c["height"]), c["fx"], c["fy"], c["cx"], c["cy"]};
  const double scale = c.count("depth_scale") ? c["depth_scale"] : 1000.0;
  const auto rows = [](std::ifstream& in) {
    std::vector<std::vector<std::string>> r;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s(line);
      std::vector<std::string> t;
      for (std::string w; s >> w;) t.push_back(w);
      r.push_back(t);
    }
    return r;
  };
  const auto g = rows(gt), cr = rows(rgb), dr = rows(dep);
  for (std::size_t i = 0; i < std::min({g.size(), cr.size(), dr.size()}); ++i) {
    auto f = std::make_shared<RgbdFrame>();
    f->color = cv::imread(dir + "/" + cr[i][1], cv::IMREAD_COLOR);
    cv::Mat d16 = cv::imread(dir + "/" + dr[i][1], cv::IMREAD_UNCHANGED);
    if (f->color.empty() || d16.empty()) return {};
    d16.convertTo(f->depth, CV_32F, 1.0 / scale);
    f->depth.setTo(0, f->depth > 8.0f);  // 65535 values: missing
    f->color_camera = f->depth_camera = K;
    if (colour) {
      f->color_camera.fx = f->color_camera.fy = colour->f;
      f->color_camera.cx = colour->cx;
      f->color_camera.cy = colour->cy;
      f->T_color_depth.translation() = Eigen::Vector3d(colour->tx_m, colour->ty_m, colour->tz_m);
    }
    if (colour_f > 0) f->color_camera.fx = f->color_camera.fy = colour_f;  // intrinsics sensitivity check
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(std::stod(g[i][1]), std::stod(g[i][2]), std::stod(g[i][3]));
    T.linear() =
        Eigen::Quaterniond(std::stod(g[i][7]), std::stod(g[i][4]), std::stod(g[i][5]), std::stod(g[i][6]))
            .normalized()
            .toRotationMatrix();
    f->T_world_camera_gt = T;
    f->index = i;
    f->stamp_s = std::stod(g[i][0]);
    f->source = "tum:" + dir;
    out.push_back(std::move(f));
  }
  return out;
}

Eigen::Isometry3d colour_truth(const RgbdFrame& a, const RgbdFrame& b) {
  const Eigen::Isometry3d& Tcd = a.T_color_depth;
  return Tcd * a.T_world_camera_gt->inverse() * *b.T_world_camera_gt * Tcd.inverse();
}

// ---------------------------------------------------------------------------------
// Pipeline through the real plugins

std::vector<Packet> run_sift(const std::vector<std::shared_ptr<const RgbdFrame>>& frames,
                             double* ms = nullptr) {
  Harness h("sift");
  for (const auto& f : frames) h.push_packet("frame", make_packet<RgbdFrame>(header_of(f->index), f));
  const auto t0 = Clock::now();
  h.run();
  if (ms) *ms = ms_since(t0);
  return h.packets("features");
}

std::vector<Packet> run_node(const std::string& type, const std::map<std::string, ParamValue>& params,
                             const std::vector<std::pair<std::string, std::vector<Packet>>>& in,
                             const std::string& out, double* ms = nullptr) {
  Harness h(type, params);
  for (const auto& [port, packets] : in)
    for (const auto& p : packets) h.push_packet(port, p);
  const auto t0 = Clock::now();
  h.run();
  if (ms) *ms = ms_since(t0);
  return h.packets(out);
}

struct Accuracy {
  int frames = 0, keyframe_pairs = 0, valid = 0;
  std::vector<double> rot, dir, inliers;
  std::map<std::string, int> failures;
};

Accuracy accuracy(const std::vector<std::shared_ptr<const RgbdFrame>>& frames,
                  const std::vector<Packet>& features,
                  const std::map<std::string, ParamValue>& matcher_params, bool gt_prior) {
  Accuracy a;
  a.frames = static_cast<int>(frames.size());
  const auto matches = run_node("matcher", matcher_params, {{"features", features}}, "matches");
  std::vector<std::pair<std::string, std::vector<Packet>>> in{{"matches", matches}};
  if (gt_prior) {
    std::vector<Packet> priors;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      RelativePose p;
      p.ref_seq = i - 1;
      p.cur_seq = i;
      p.T_ref_cur = frames[i - 1]->T_world_camera_gt->inverse() * *frames[i]->T_world_camera_gt;
      priors.push_back(make_packet<RelativePose>(header_of(i), std::make_shared<const RelativePose>(p)));
    }
    in.push_back({"prior", priors});
  }
  const auto poses = run_node("five_point", {}, in, "pose");
  for (const auto& p : poses) {
    const auto pose = p.as<RelativePose>();
    if (pose->status == "not a keyframe" || pose->status == "first keyframe") continue;
    ++a.keyframe_pairs;
    if (!pose->valid) {
      ++a.failures[pose->status.substr(0, 40)];
      continue;
    }
    ++a.valid;
    const Eigen::Isometry3d truth = colour_truth(*frames[pose->ref_seq], *frames[pose->cur_seq]);
    a.rot.push_back(rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()));
    a.dir.push_back(direction_error_deg(pose->T_ref_cur.translation(), truth.translation()));
    a.inliers.push_back(pose->inliers);
  }
  return a;
}

// Every pair (i, i+g), g = 1..max_gap, matched and estimated directly (FLANN + ratio +
// mutual, estimate_five_point with default options): error against ground truth by
// frame gap, i.e. by baseline. `inverse_gt` reads the poses as world-to-camera instead
// (the pose-convention check).
void pair_diagnostics(const char* title, const std::vector<std::shared_ptr<const RgbdFrame>>& frames,
                      const std::vector<Packet>& features, int max_gap, bool inverse_gt) {
  std::vector<std::shared_ptr<const Features>> f;
  for (const auto& p : features) f.push_back(p.as<Features>());
  if (f.size() != frames.size()) return;
  colour::MatchOptions mo;
  std::vector<std::unique_ptr<colour::DescriptorIndex>> index;
  for (const auto& x : f) index.push_back(std::make_unique<colour::DescriptorIndex>(x->descriptors, mo));
  struct Row {
    int lo = 0, hi = 0, pairs = 0;
    std::vector<double> baseline_mm, angle, rot, dir;
  };
  std::vector<Row> rows;
  for (const auto& [lo, hi] : {std::pair{1, 1}, {2, 2}, {3, 4}, {5, 7}, {8, 11}, {12, 15}, {16, 1000}}) {
    rows.emplace_back();
    rows.back().lo = lo;
    rows.back().hi = hi;
  }
  std::vector<double> all_rot, all_dir;
  for (std::size_t a = 0; a < f.size(); ++a)
    for (std::size_t b = a + 1; b < f.size() && static_cast<int>(b - a) <= max_gap; ++b) {
      const auto m =
          colour::match_descriptors(*index[a], f[b]->descriptors, index[b].get(), f[a]->descriptors, mo);
      std::vector<cv::Point2d> pa, pb;
      for (const auto& d : m.matches) {
        pa.emplace_back(f[a]->keypoints[d.trainIdx].pt.x, f[a]->keypoints[d.trainIdx].pt.y);
        pb.emplace_back(f[b]->keypoints[d.queryIdx].pt.x, f[b]->keypoints[d.queryIdx].pt.y);
      }
      const auto r = colour::estimate_five_point(pa, pb, f[a]->camera.K(), {});
      const Eigen::Isometry3d& Tcd = frames[a]->T_color_depth;
      Eigen::Isometry3d Ta = *frames[a]->T_world_camera_gt, Tb = *frames[b]->T_world_camera_gt;
      if (inverse_gt) {
        Ta = Ta.inverse();
        Tb = Tb.inverse();
      }
      const Eigen::Isometry3d truth = Tcd * Ta.inverse() * Tb * Tcd.inverse();
      for (auto& row : rows) {
        const int g = static_cast<int>(b - a);
        if (g < row.lo || g > row.hi) continue;
        ++row.pairs;
        if (!r.valid) continue;
        row.baseline_mm.push_back(truth.translation().norm() * 1000);
        row.angle.push_back(Eigen::AngleAxisd(truth.rotation()).angle() * 180 / M_PI);
        row.rot.push_back(rotation_error_deg(r.T_ref_cur.rotation(), truth.rotation()));
        row.dir.push_back(direction_error_deg(r.T_ref_cur.translation(), truth.translation()));
        if (g >= 3) {
          all_rot.push_back(row.rot.back());
          all_dir.push_back(row.dir.back());
        }
      }
    }
  std::printf("\n%s\n\n", title);
  std::printf(
      "| gap [frames] | valid/pairs | baseline p50 [mm] | rotation p50 [deg] | rot err p50 | rot err p90 | "
      "dir err p50 | dir err p90 |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& row : rows) {
    if (row.pairs == 0) continue;
    std::printf("| %d-%d | %zu/%d | %.1f | %.2f | %.3f | %.3f | %.2f | %.2f |\n", row.lo,
                std::min(row.hi, max_gap), row.rot.size(), row.pairs, median(row.baseline_mm),
                median(row.angle), median(row.rot), percentile(row.rot, 0.9), median(row.dir),
                percentile(row.dir, 0.9));
  }
  std::printf("| all >= 3 | %zu | | | %.3f | %.3f | %.2f | %.2f |\n", all_rot.size(), median(all_rot),
              percentile(all_rot, 0.9), median(all_dir), percentile(all_dir, 0.9));
}

// Conditioning floor: the same pairs (gap 3..max_gap), but with SIMULATED matches: each
// real ref keypoint with registered depth (depth pixels moved into the colour camera with
// the frame's intrinsics and T_color_depth) is moved by the ground-truth colour motion and
// projected with the same K, plus Gaussian pixel noise. What the estimator can do on this
// camera, motion and scene with a perfect camera model and perfect truth.
void conditioning_floor(const std::vector<std::shared_ptr<const RgbdFrame>>& frames,
                        const std::vector<Packet>& features, int max_gap) {
  std::vector<std::shared_ptr<const Features>> f;
  for (const auto& p : features) f.push_back(p.as<Features>());
  if (f.size() != frames.size()) return;
  std::vector<cv::Mat> z_colour;  // depth [m] in the colour image (z-buffered splat)
  for (const auto& fr : frames) {
    const PinholeCamera& dc = fr->depth_camera;
    const PinholeCamera& cc = fr->color_camera;
    cv::Mat z(cc.height, cc.width, CV_32F, cv::Scalar(0));
    for (int v = 0; v < fr->depth.rows; ++v)
      for (int u = 0; u < fr->depth.cols; ++u) {
        const float d = fr->depth.at<float>(v, u);
        if (!(d > 0.2f)) continue;
        const Eigen::Vector3d Y =
            fr->T_color_depth * Eigen::Vector3d((u - dc.cx) / dc.fx * d, (v - dc.cy) / dc.fy * d, d);
        const int iu = static_cast<int>(std::lround(cc.fx * Y.x() / Y.z() + cc.cx));
        const int iv = static_cast<int>(std::lround(cc.fy * Y.y() / Y.z() + cc.cy));
        if (iu < 0 || iv < 0 || iu >= z.cols || iv >= z.rows) continue;
        float& o = z.at<float>(iv, iu);
        if (o == 0 || Y.z() < o) o = static_cast<float>(Y.z());
      }
    z_colour.push_back(z);
  }
  colour::MatchOptions mo;
  std::vector<std::unique_ptr<colour::DescriptorIndex>> index;
  for (const auto& x : f) index.push_back(std::make_unique<colour::DescriptorIndex>(x->descriptors, mo));
  std::printf(
      "\nconditioning floor: simulated matches at the real keypoints (gap 3-%d, measured calibration)\n\n",
      max_gap);
  std::printf("| pixel noise sigma [px] | pairs | rot err p50 | rot err p90 | dir err p50 | dir err p90 |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const double sigma : {0.3, 0.5, 0.7, 1.0}) {
    cv::RNG rng(7);
    std::vector<double> rot, dir;
    for (std::size_t a = 0; a < f.size(); ++a)
      for (std::size_t b = a + 3; b < f.size() && static_cast<int>(b - a) <= max_gap; ++b) {
        const auto m =
            colour::match_descriptors(*index[a], f[b]->descriptors, index[b].get(), f[a]->descriptors, mo);
        const Eigen::Matrix3d K = f[a]->camera.K();
        const Eigen::Isometry3d& Tcd = frames[a]->T_color_depth;
        const Eigen::Isometry3d truth =
            Tcd * frames[a]->T_world_camera_gt->inverse() * *frames[b]->T_world_camera_gt * Tcd.inverse();
        const Eigen::Isometry3d T_cur_ref = truth.inverse();
        std::vector<cv::Point2d> pa, pb;
        for (const auto& d : m.matches) {
          const cv::Point2f q = f[a]->keypoints[d.trainIdx].pt;
          const int iu = std::clamp(static_cast<int>(std::lround(q.x)), 0, z_colour[a].cols - 1);
          const int iv = std::clamp(static_cast<int>(std::lround(q.y)), 0, z_colour[a].rows - 1);
          const float z = z_colour[a].at<float>(iv, iu);
          if (z <= 0) continue;
          const Eigen::Vector3d X = z * (K.inverse() * Eigen::Vector3d(q.x, q.y, 1));
          const Eigen::Vector3d y = K * (T_cur_ref * X);
          pa.emplace_back(q.x + rng.gaussian(sigma), q.y + rng.gaussian(sigma));
          pb.emplace_back(y.x() / y.z() + rng.gaussian(sigma), y.y() / y.z() + rng.gaussian(sigma));
        }
        const auto r = colour::estimate_five_point(pa, pb, K, {});
        if (!r.valid) continue;
        rot.push_back(rotation_error_deg(r.T_ref_cur.rotation(), truth.rotation()));
        dir.push_back(direction_error_deg(r.T_ref_cur.translation(), truth.translation()));
      }
    std::printf("| %.1f | %zu | %.3f | %.3f | %.2f | %.2f |\n", sigma, rot.size(), median(rot),
                percentile(rot, 0.9), median(dir), percentile(dir, 0.9));
  }
}

// How kKitchenColour was measured: depth discontinuities (near side of a > 8 % depth
// jump) back-projected with the depth intrinsics, moved by t = (tx, ty, 0), projected with
// a colour pinhole (f, cx, cy) must land on colour edges. Score = mean blurred colour
// gradient magnitude at the projected points (bilinear), maximised by coordinate descent
// from a coarse grid optimum. Every 2nd frame.
void register_colour_to_depth(const std::vector<std::shared_ptr<const RgbdFrame>>& frames) {
  struct EdgePoint {
    int frame;
    Eigen::Vector3d X;
  };
  std::vector<EdgePoint> pts;
  std::vector<cv::Mat> grad;
  for (std::size_t fi = 0; fi < frames.size(); fi += 2) {
    const RgbdFrame& fr = *frames[fi];
    const PinholeCamera& dc = fr.depth_camera;
    cv::Mat g, gx, gy, mag;
    cv::cvtColor(fr.color, g, cv::COLOR_BGR2GRAY);
    g.convertTo(g, CV_32F);
    cv::GaussianBlur(g, g, cv::Size(0, 0), 1.5);
    cv::Sobel(g, gx, CV_32F, 1, 0);
    cv::Sobel(g, gy, CV_32F, 0, 1);
    cv::magnitude(gx, gy, mag);
    cv::GaussianBlur(mag, mag, cv::Size(0, 0), 1.5);
    grad.push_back(mag);
    const cv::Mat& d = fr.depth;
    for (int v = 1; v + 1 < d.rows; ++v)
      for (int u = 1; u + 1 < d.cols; ++u) {
        const float z = d.at<float>(v, u);
        if (!(z > 0.3f)) continue;
        bool edge = false;
        for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const float zn = d.at<float>(v + dv, u + du);
          edge = edge || (zn > 0 && zn - z > 0.08f * z);
        }
        if (edge)
          pts.push_back({static_cast<int>(grad.size()) - 1,
                         Eigen::Vector3d((u - dc.cx) / dc.fx * z, (v - dc.cy) / dc.fy * z, z)});
      }
  }
  const auto score = [&](const double* q) {  // f, cx, cy, tx, ty
    double sum = 0;
    int n = 0;
    for (const auto& p : pts) {
      const double zx = p.X.z();
      const double u = q[0] * (p.X.x() + q[3]) / zx + q[1], v = q[0] * (p.X.y() + q[4]) / zx + q[2];
      if (u < 1 || v < 1 || u >= grad[0].cols - 2 || v >= grad[0].rows - 2) continue;
      const int iu = static_cast<int>(u), iv = static_cast<int>(v);
      const double a = u - iu, b = v - iv;
      const cv::Mat& G = grad[p.frame];
      sum += (1 - a) * (1 - b) * G.at<float>(iv, iu) + a * (1 - b) * G.at<float>(iv, iu + 1) +
             (1 - a) * b * G.at<float>(iv + 1, iu) + a * b * G.at<float>(iv + 1, iu + 1);
      ++n;
    }
    return n ? sum / n : 0.0;
  };
  const PinholeCamera& dc = frames[0]->depth_camera;
  double q[5] = {dc.fx, dc.cx, dc.cy, 0, 0};
  const double nominal = score(q);
  double best = -1;
  for (double f = 480; f <= 620; f += 10)
    for (double cx = dc.cx - 30; cx <= dc.cx + 30; cx += 5)
      for (double cy = dc.cy - 30; cy <= dc.cy + 30; cy += 5)
        for (double tx = -0.05; tx <= 0.0501; tx += 0.025) {
          const double t[5] = {f, cx, cy, tx, 0};
          const double sc = score(t);
          if (sc > best) {
            best = sc;
            std::copy(t, t + 5, q);
          }
        }
  double h[5] = {4, 2, 2, 0.004, 0.004};
  for (int round = 0; round < 6; ++round) {
    for (int it = 0; it < 30; ++it) {
      bool moved = false;
      for (int k = 0; k < 5; ++k)
        for (const double sgn : {1.0, -1.0}) {
          double t[5];
          std::copy(q, q + 5, t);
          t[k] += sgn * h[k];
          const double sc = score(t);
          if (sc > best) {
            best = sc;
            std::copy(t, t + 5, q);
            moved = true;
          }
        }
      if (!moved) break;
    }
    for (double& x : h) x *= 0.5;
  }
  std::printf(
      "\ncolour-to-depth registration (%zu depth-edge points, %zu frames): colour f %.1f px, c (%.1f, %.1f), "
      "T_color_depth t = (%.4f, %.4f, 0) m: edge score %.2f; camera.yaml as is (f %.0f, t = 0): %.2f\n",
      pts.size(), grad.size(), q[0], q[1], q[2], q[3], q[4], best, dc.fx, nominal);
}

void print_accuracy(const char* name, const Accuracy& a) {
  std::printf("| %-34s | %6d | %5d/%-5d | %9.4f | %9.4f | %9.3f | %9.3f | %7.0f |\n", name, a.frames, a.valid,
              a.keyframe_pairs, median(a.rot), percentile(a.rot, 0.9), median(a.dir), percentile(a.dir, 0.9),
              median(a.inliers));
  for (const auto& [why, n] : a.failures) std::printf("|   invalid x%d: %s\n", n, why.c_str());
}

// ---------------------------------------------------------------------------------
// Executor: an in-memory frame source, to time sift alone with parallel: 1 / 2.

std::vector<std::shared_ptr<const RgbdFrame>> g_frames;
int g_repeat = 1;

class MemoryFrames : public Node {
 public:
  static constexpr Output<RgbdFrame> kFrame{"frame", "pre-loaded frames"};
  static void describe(NodeSpec& s) {
    s.doc("Benchmark source: emits pre-loaded frames.").traits(kSource);
    s.output(kFrame);
  }
  explicit MemoryFrames(const NodeConfig&) {}
  void process(Context& ctx) override {
    const std::size_t n = g_frames.size() * static_cast<std::size_t>(g_repeat);
    if (i_ >= n) {
      ctx.finish();
      return;
    }
    ctx.emit(kFrame, g_frames[i_ % g_frames.size()], header_of(i_));
    ++i_;
  }

 private:
  std::size_t i_ = 0;
};

struct GraphRun {
  double fps = 0;          ///< delivered frames per wall second
  double cpu_ms = 0;       ///< process CPU per delivered frame [ms]
  double concurrency = 0;  ///< mean sift steps in flight (busy time of all instances / elapsed)
  std::size_t delivered = 0;
};

// memory source -> sift (`parallel`, `cv_threads` node params) on `threads` executor workers.
GraphRun run_graph(int parallel, int threads, int cv_threads) {
  Registry reg;
  reg.add_node<MemoryFrames>("bench_frames");
  PluginLoader loader;
  LoadOptions lo;
  lo.loader = &loader;
  const std::string yaml =
      "graph: colour_bench\nnodes:\n  frames:\n    type: bench_frames\n  sift:\n    type: sift\n"
      "    parallel: " +
      std::to_string(parallel) + "\n    params: { cv_threads: " + std::to_string(cv_threads) +
      " }\n    inputs: { frame: { from: frames.frame, queue: 8 } }\n";
  const GraphDef g = load_graph_string(yaml, reg, lo);
  ExecutorOptions eo;
  eo.threads = threads;
  std::atomic<std::size_t> n{0};
  eo.taps.push_back({"sift.features", [&](const Packet&) { ++n; }});
  Executor ex(g, reg, eo);
  const double c0 = cpu_ms();
  const auto t0 = Clock::now();
  const RunResult r = ex.run();
  const double s = ms_since(t0) / 1000.0;
  GraphRun out;
  out.cpu_ms = (cpu_ms() - c0) / std::max<std::size_t>(1, n);
  if (r.status != RunStatus::kOk) std::printf("graph failed: %s\n", r.error.c_str());
  out.delivered = n;
  for (const auto& nm : r.metrics.nodes)
    if (nm.type == "sift") out.concurrency += nm.busy_s;
  out.concurrency /= std::max(1e-9, s);
  out.fps = static_cast<double>(n) / s;
  return out;
}

// Best (highest throughput) of `reps` runs: other processes only ever slow a run down.
GraphRun best_run(int parallel, int threads, int cv_threads, int reps) {
  GraphRun best;
  for (int i = 0; i < reps; ++i) {
    const GraphRun r = run_graph(parallel, threads, cv_threads);
    if (r.fps > best.fps) best = r;
  }
  return best;
}

/// "1-min 5-min 15-min" load averages (what `uptime` prints).
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace

int main(int argc, char** argv) {
  int n_frames = 60;
  bool parallel = true;
  int cv_threads = -1;
  double kitchen_f = 0;
  int parallel_reps = 2;
  bool kitchen_register = false;
  bool parallel_only = false;
  std::string data =
      std::getenv("RGBDFLOW_TEST_DATA") ? std::getenv("RGBDFLOW_TEST_DATA") : "/work/shared/data";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      n_frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--data") && i + 1 < argc)
      data = argv[++i];
    else if (!std::strcmp(argv[i], "--no-parallel"))
      parallel = false;
    else if (!std::strcmp(argv[i], "--cv-threads") && i + 1 < argc)
      cv_threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--kitchen-f") && i + 1 < argc)
      kitchen_f = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--parallel-only"))
      parallel_only = true;
    else if (!std::strcmp(argv[i], "--kitchen-register"))
      kitchen_register = true;
    else if (!std::strcmp(argv[i], "--parallel-reps") && i + 1 < argc)
      parallel_reps = std::max(1, std::atoi(argv[++i]));
  }
  if (cv_threads >= 0) cv::setNumThreads(cv_threads);
  std::printf("colour_bench: OpenCV %s, cv::getNumThreads() = %d\n\n", CV_VERSION, cv::getNumThreads());

  std::map<std::string, std::vector<std::shared_ptr<const RgbdFrame>>> sets;
  std::map<std::string, std::vector<Packet>> feats;
  if (parallel_only) {
    sets["kitchen"] = kitchen_frames(data + "/kitchen-50");
    if (sets["kitchen"].empty()) {
      sets.erase("kitchen");
      sets["room"] = synthetic_frames("room", n_frames);
    }
  } else {
    // ---- Accuracy ------------------------------------------------------------------
    std::printf("## Accuracy per keyframe pair (sift -> matcher -> five_point, default parameters)\n\n");
    std::printf("| %-34s | %6s | %11s | %9s | %9s | %9s | %9s | %7s |\n", "sequence", "frames", "valid/pairs",
                "rot p50", "rot p90", "dir p50", "dir p90", "inliers");
    std::printf("|%s|\n", std::string(120, '-').c_str());
    for (const std::string scene : {"room", "corridor"}) {
      sets[scene] = synthetic_frames(scene, n_frames);
      feats[scene] = run_sift(sets[scene]);
      print_accuracy(("synthetic " + scene).c_str(), accuracy(sets[scene], feats[scene], {}, false));
      print_accuracy(("synthetic " + scene + " + GT prior").c_str(),
                     accuracy(sets[scene], feats[scene], {}, true));
    }
    const auto kitchen = kitchen_frames(data + "/kitchen-50");
    if (!kitchen.empty()) {
      sets["kitchen"] = kitchen;
      feats["kitchen"] = run_sift(kitchen);
      print_accuracy("kitchen-50", accuracy(kitchen, feats["kitchen"], {}, false));
      print_accuracy("kitchen-50 + GT prior", accuracy(kitchen, feats["kitchen"], {}, true));
      print_accuracy("kitchen-50, keyframe_share 0.5",
                     accuracy(kitchen, feats["kitchen"], {{"keyframe_share", 0.5}}, false));
      print_accuracy(
          "kitchen-50, keyframe_max_gap 5, share 0",
          accuracy(kitchen, feats["kitchen"], {{"keyframe_share", 0.0}, {"keyframe_max_gap", 5}}, false));
      const auto kc = kitchen_frames(data + "/kitchen-50", 0, &kKitchenColour);
      sets["kitchen-cal"] = kc;
      feats["kitchen-cal"] = run_sift(kc);
      print_accuracy("kitchen-50, measured colour calib.", accuracy(kc, feats["kitchen-cal"], {}, false));
      print_accuracy("kitchen-50, measured calib. + GT prior", accuracy(kc, feats["kitchen-cal"], {}, true));
      print_accuracy(
          "kitchen-50, measured calib., gap 5",
          accuracy(kc, feats["kitchen-cal"], {{"keyframe_share", 0.0}, {"keyframe_max_gap", 5}}, false));
      if (kitchen_f > 0) {
        const auto kf = kitchen_frames(data + "/kitchen-50", kitchen_f);
        const std::string label =
            "kitchen-50, colour f = " + std::to_string(static_cast<int>(kitchen_f)) + " px";
        print_accuracy(label.c_str(), accuracy(kf, run_sift(kf), {}, false));
      }
    } else {
      std::printf("| kitchen-50 not found under %s: skipped\n", data.c_str());
    }
    std::printf(
        "\nrot: rotation error [deg]; dir: translation-direction error [deg]; truth = colour-camera motion "
        "T_cd T_wd(ref)^-1 T_wd(cur) T_cd^-1.\n");
    if (sets.count("kitchen")) {
      std::printf("\n## kitchen-50: every frame pair (i, i+g), g <= 15, against ground truth\n");
      pair_diagnostics(
          "camera.yaml as is (colour = depth nominal 585 px, T_color_depth = I), poses camera-to-world",
          sets["kitchen"], feats["kitchen"], 15, false);
      pair_diagnostics("convention check: the same, poses read as world-to-camera", sets["kitchen"],
                       feats["kitchen"], 15, true);
      pair_diagnostics("measured colour calibration (f 528, c (319, 240), T_color_depth t = (-0.02, 0, 0) m)",
                       sets["kitchen-cal"], feats["kitchen-cal"], 15, false);
      conditioning_floor(sets["kitchen-cal"], feats["kitchen-cal"], 15);
      if (kitchen_register) register_colour_to_depth(sets["kitchen"]);
      sets.erase("kitchen-cal");  // same images as "kitchen": no second speed row
    }
    std::printf("\n");

  }  // !parallel_only

  // ---- Speed ----------------------------------------------------------------------
  if (!parallel_only) std::printf("## Speed (one thread of work; ms)\n\n");
  for (auto& [name, frames] : sets) {
    if (parallel_only) break;
    colour::SiftDetector sift({});
    std::vector<double> t_sift, c_sift;
    std::vector<colour::SiftResult> res;
    for (std::size_t i = 0; i < std::min<std::size_t>(frames.size(), 31); ++i) {
      const auto t0 = Clock::now();
      const double c0 = cpu_ms();
      res.push_back(sift.detect(frames[i]->color));
      c_sift.push_back(cpu_ms() - c0);
      t_sift.push_back(ms_since(t0));
    }
    std::vector<double> kps;
    for (const auto& r : res) kps.push_back(static_cast<double>(r.keypoints.size()));
    // Matching every 3rd pair (i, i+3): FLANN vs brute force, with index build.
    std::vector<double> t_flann, t_bf, n_flann, n_bf, t_ransac, t_lm, c_flann, c_bf, c_fp;
    int same = 0, total = 0;
    for (std::size_t i = 0; i + 3 < res.size(); i += 3) {
      colour::MatchOptions fo, bo;
      bo.algorithm = colour::MatchAlgorithm::kBruteForce;
      auto t0 = Clock::now();
      double c0 = cpu_ms();
      colour::DescriptorIndex fr(res[i].descriptors, fo), fc(res[i + 3].descriptors, fo);
      const auto mf = colour::match_descriptors(fr, res[i + 3].descriptors, &fc, res[i].descriptors, fo);
      t_flann.push_back(ms_since(t0));
      c_flann.push_back(cpu_ms() - c0);
      t0 = Clock::now();
      c0 = cpu_ms();
      colour::DescriptorIndex br(res[i].descriptors, bo), bc(res[i + 3].descriptors, bo);
      const auto mb = colour::match_descriptors(br, res[i + 3].descriptors, &bc, res[i].descriptors, bo);
      t_bf.push_back(ms_since(t0));
      c_bf.push_back(cpu_ms() - c0);
      n_flann.push_back(static_cast<double>(mf.matches.size()));
      n_bf.push_back(static_cast<double>(mb.matches.size()));
      std::map<int, int> bmap;
      for (const auto& d : mb.matches) bmap[d.queryIdx] = d.trainIdx;
      for (const auto& d : mf.matches) {
        ++total;
        same += bmap.count(d.queryIdx) && bmap[d.queryIdx] == d.trainIdx;
      }
      std::vector<cv::Point2d> a, b;
      for (const auto& d : mf.matches) {
        a.emplace_back(res[i].keypoints[d.trainIdx].pt.x, res[i].keypoints[d.trainIdx].pt.y);
        b.emplace_back(res[i + 3].keypoints[d.queryIdx].pt.x, res[i + 3].keypoints[d.queryIdx].pt.y);
      }
      c0 = cpu_ms();
      const auto fp = colour::estimate_five_point(a, b, frames[i]->color_camera.K(), {});
      c_fp.push_back(cpu_ms() - c0);
      t_ransac.push_back(fp.ransac_ms);
      t_lm.push_back(fp.refine_ms);
    }
    std::printf("- %-9s %dx%d, %.0f keypoints/frame (p50):\n", name.c_str(), frames[0]->color.cols,
                frames[0]->color.rows, median(kps));
    std::printf("    SIFT                         %7.1f ms wall, %7.1f ms CPU per frame\n", median(t_sift),
                median(c_sift));
    std::printf(
        "    FLANN kd-tree (4 trees, 32 checks) + ratio + mutual %7.2f ms wall, %7.2f ms CPU per pair, %.0f "
        "matches\n",
        median(t_flann), median(c_flann), median(n_flann));
    std::printf(
        "    brute force   + ratio + mutual %7.2f ms wall, %7.2f ms CPU per pair, %.0f matches; %.1f %% of "
        "FLANN matches identical to brute force\n",
        median(t_bf), median(c_bf), median(n_bf), total ? 100.0 * same / total : 0.0);
    std::printf(
        "    five-point USAC_ACCURATE + recoverPose %.2f ms wall; LM refinement %.2f ms wall; whole "
        "estimate %.2f ms CPU per pair\n\n",
        median(t_ransac), median(t_lm), median(c_fp));
  }

  // ---- Node overhead ----------------------------------------------------------------
  const auto& ov_frames = sets.count("kitchen") ? sets["kitchen"] : sets["room"];
  std::vector<std::shared_ptr<const RgbdFrame>> ov(
      ov_frames.begin(), ov_frames.begin() + std::min<std::ptrdiff_t>(20, ov_frames.size()));
  std::printf("## Node overhead (sift on %zu frames; best of 3, wall and CPU)\n\n", ov.size());
  double best_direct = 1e30, best_node = 1e30, cpu_direct = 1e30, cpu_node = 1e30;
  for (int rep = 0; rep < 3; ++rep) {
    cv::Ptr<cv::SIFT> s = cv::SIFT::create();
    auto t0 = Clock::now();
    double c0 = cpu_ms();
    for (const auto& f : ov) {
      cv::Mat grey;
      cv::cvtColor(f->color, grey, cv::COLOR_BGR2GRAY);
      std::vector<cv::KeyPoint> k;
      cv::Mat d;
      s->detectAndCompute(grey, cv::noArray(), k, d);
    }
    best_direct = std::min(best_direct, ms_since(t0));
    cpu_direct = std::min(cpu_direct, cpu_ms() - c0);
    double node_ms = 0;
    c0 = cpu_ms();
    run_sift(ov, &node_ms);
    cpu_node = std::min(cpu_node, cpu_ms() - c0);
    best_node = std::min(best_node, node_ms);
  }
  std::printf(
      "- direct cv::SIFT loop %.1f ms wall / %.1f ms CPU, sift node via Harness %.1f ms wall / %.1f ms CPU: "
      "ratio %.3f wall, %.3f CPU (target <= 1.05)\n",
      best_direct, cpu_direct, best_node, cpu_node, best_node / best_direct, cpu_node / cpu_direct);
  if (!parallel_only) {
    // five_point node vs estimate_five_point on the same keyframe matches.
    // On the corridor with a keyframe every 3rd frame: enough pairs for a measurable total.
    const auto matches = run_node("matcher", {{"keyframe_share", 0.0}, {"keyframe_max_gap", 3}},
                                  {{"features", feats["corridor"]}}, "matches");
    double best_d = 1e30, best_n = 1e30, cd = 1e30, cn = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
      auto t0 = Clock::now();
      double c0 = cpu_ms();
      for (const auto& p : matches) {
        const auto m = p.as<Matches>();
        if (!m->keyframe || !m->valid) continue;
        std::vector<cv::Point2d> a, b;
        for (const auto& x : m->matches) {
          a.emplace_back(m->ref->keypoints[x.ref].pt.x, m->ref->keypoints[x.ref].pt.y);
          b.emplace_back(m->cur->keypoints[x.cur].pt.x, m->cur->keypoints[x.cur].pt.y);
        }
        (void)colour::estimate_five_point(a, b, m->cur->camera.K(), {});
      }
      best_d = std::min(best_d, ms_since(t0));
      cd = std::min(cd, cpu_ms() - c0);
      double n_ms = 0;
      c0 = cpu_ms();
      run_node("five_point", {}, {{"matches", matches}}, "pose", &n_ms);
      cn = std::min(cn, cpu_ms() - c0);
      best_n = std::min(best_n, n_ms);
    }
    std::printf(
        "- direct estimate_five_point loop %.1f ms wall / %.1f ms CPU, five_point node via Harness %.1f ms "
        "wall / %.1f ms CPU: ratio %.3f wall, %.3f CPU\n",
        best_d, cd, best_n, cn, best_n / best_d, cn / cd);
  }

  // ---- Parallel ----------------------------------------------------------------------
  if (parallel) {
    // sift alone in the executor. OpenCV single-threaded in every configuration that is
    // compared (sift param cv_threads: 1), so parallel: 1 is one core of work and
    // parallel: 2 can at best double it; the OpenCV-threaded parallel: 1 is a reference.
    const auto& src = sets.count("kitchen") ? sets["kitchen"] : sets["room"];
    g_frames.assign(src.begin(), src.begin() + std::min<std::ptrdiff_t>(n_frames, src.size()));
    g_repeat = 2;
    const std::string load_before = load_average();
    // The direct loop at the same OpenCV setting (one thread) as the executor runs.
    cv::setNumThreads(1);
    double loop_ms = 1e30, loop_cpu = 1e30;
    for (int rep = 0; rep < parallel_reps; ++rep) {
      cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
      const auto t0 = Clock::now();
      const double c0 = cpu_ms();
      for (int k = 0; k < g_repeat; ++k)
        for (const auto& f : g_frames) {
          cv::Mat grey, d;
          std::vector<cv::KeyPoint> kp;
          cv::cvtColor(f->color, grey, cv::COLOR_BGR2GRAY);
          sift->detectAndCompute(grey, cv::noArray(), kp, d);
        }
      const double n = static_cast<double>(g_frames.size() * g_repeat);
      loop_ms = std::min(loop_ms, ms_since(t0) / n);
      loop_cpu = std::min(loop_cpu, (cpu_ms() - c0) / n);
    }
    // The machine's own limit: the same frames on 1 and on 2 plain std::threads, no framework.
    // If two threads do not get ~2x here, no executor can (other processes; note that with
    // kernel.sched_autogroup_enabled=1 CPU is shared per session, so nice does not help).
    const auto raw_fps = [&](int nt) {
      const auto t0 = Clock::now();
      std::vector<std::thread> th;
      for (int t = 0; t < nt; ++t)
        th.emplace_back([&, t] {
          colour::SiftDetector sd({});
          const std::size_t n = g_frames.size() * static_cast<std::size_t>(g_repeat);
          for (std::size_t i = static_cast<std::size_t>(t); i < n; i += static_cast<std::size_t>(nt))
            (void)sd.detect(g_frames[i % g_frames.size()]->color);
        });
      for (auto& x : th) x.join();
      return static_cast<double>(g_frames.size() * g_repeat) / (ms_since(t0) / 1000.0);
    };
    double raw1 = 0, raw2 = 0;
    for (int rep = 0; rep < parallel_reps; ++rep) {
      raw1 = std::max(raw1, raw_fps(1));
      raw2 = std::max(raw2, raw_fps(2));
    }
    const GraphRun e1 = best_run(1, 1, 1, parallel_reps);
    // parallel: 1 and parallel: 2 alternate, so a change of load hits both alike.
    GraphRun p1, p2;
    for (int rep = 0; rep < parallel_reps; ++rep) {
      const GraphRun a = run_graph(1, 2, 1);
      if (a.fps > p1.fps) p1 = a;
      const GraphRun b = run_graph(2, 2, 1);
      if (b.fps > p2.fps) p2 = b;
    }
    const GraphRun p1cv = best_run(1, 2, 2, parallel_reps);
    const std::string load_after = load_average();
    std::printf("\n## Executor: memory source -> sift, %zu frames (%zu distinct, x%d), best of %d runs\n\n",
                p1.delivered, g_frames.size(), g_repeat, parallel_reps);
    std::printf(
        "| configuration | frames/s | ms/frame | CPU ms/frame | cores obtained (CPU/wall) | sift steps in "
        "flight "
        "|\n|---|---|---|---|---|---|\n");
    const auto row = [](const char* name, const GraphRun& r) {
      std::printf("| %s | %.2f | %.1f | %.1f | %.2f | %.2f |\n", name, r.fps, 1000.0 / r.fps, r.cpu_ms,
                  r.cpu_ms * r.fps / 1000.0, r.concurrency);
    };
    row("1 worker,  parallel: 1, cv_threads 1", e1);
    row("2 workers, parallel: 1, cv_threads 1", p1);
    row("2 workers, parallel: 2, cv_threads 1", p2);
    row("2 workers, parallel: 1, cv_threads 2 (OpenCV's own threads)", p1cv);
    std::printf(
        "\n- executor overhead (OpenCV 1 thread both): 1 worker %.1f ms/frame wall, %.1f ms CPU vs direct "
        "cv::SIFT loop %.1f ms wall, %.1f ms CPU: ratio %.3f wall, %.3f CPU\n",
        1000.0 / e1.fps, e1.cpu_ms, loop_ms, loop_cpu, (1000.0 / e1.fps) / loop_ms, e1.cpu_ms / loop_cpu);
    std::printf("- parallel: 2 vs OpenCV-threaded parallel: 1: %.2fx\n", p2.fps / p1cv.fps);
    std::printf(
        "- machine limit, no framework: SIFT on 1 std::thread %.2f frames/s, on 2 std::threads %.2f "
        "frames/s: "
        "%.2fx\n",
        raw1, raw2, raw2 / raw1);
    std::printf(
        "- cores obtained = CPU / wall: the speed-up cannot exceed the ratio of cores the two runs got "
        "(%.2f / %.2f); steps in flight ~2 and equal CPU per frame = no serialisation in the node\n",
        p2.cpu_ms * p2.fps / 1000.0, p1.cpu_ms * p1.fps / 1000.0);
    if (e1.delivered != p1.delivered || p1.delivered != p2.delivered || p2.delivered != p1cv.delivered)
      std::printf("- delivered %zu / %zu / %zu / %zu\n", e1.delivered, p1.delivered, p2.delivered,
                  p1cv.delivered);
    std::printf(
        "\nPARALLEL SPEED-UP sift parallel: 2 / parallel: 1 (2 workers, OpenCV 1 thread) = %.2fx "
        "(target >= 1.8x; 2 plain threads on this machine now: %.2fx) | load average before %s, after %s "
        "| %u hardware threads\n",
        p2.fps / p1.fps, raw2 / raw1, load_before.c_str(), load_after.c_str(),
        std::thread::hardware_concurrency());
  }
  return 0;
}
