// Depth sequences with ground truth for the depth benchmarks (bench_mapping_icp,
// bench_depth_tracking): the synthetic scenes rendered to depth only, TUM-layout
// recordings read with io::TumReader, and the small statistics both print.
// Header-only; the including target links rgbdflow_io and rgbdflow_eval, and
// rgbdflow_synthetic with RGBDFLOW_HAVE_SYNTH=1 for the synthetic scenes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/io/tum_dataset.hpp"
#ifdef RGBDFLOW_HAVE_SYNTH
#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/synthetic/scene.hpp"
#endif

namespace rgbdflow::bench {

struct DepthSequence {
  std::string name;
  PinholeCamera k;
  std::vector<cv::Mat> depth;         ///< CV_32F [m], 0 = missing
  std::vector<Eigen::Isometry3d> gt;  ///< T_world_camera per frame
  std::vector<double> stamps;         ///< [s]
};

/// CPU time of the calling thread [ms]: on a shared machine wall time would measure
/// the neighbours.
inline double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

#ifdef RGBDFLOW_HAVE_SYNTH
/// The first `frames` frames (all when <= 0) of a synthetic scene, depth clipped at 3 m.
inline DepthSequence synth_depth_sequence(synth::SceneKind kind, int frames) {
  synth::SequenceOptions so;
  so.kind = kind;
  const synth::Sequence seq(so);
  synth::SensorOptions sensor = synth::default_sensor(kind);
  sensor.depth_max_m = 3.0;
  synth::Renderer r(sensor);
  const auto& c = sensor.depth_camera;
  DepthSequence s{synth::scene_kind_name(kind), {c.width, c.height, c.fx, c.fy, c.cx, c.cy}, {}, {}, {}};
  const int n = frames > 0 ? std::min(frames, seq.frames()) : seq.frames();
  for (int i = 0; i < n; ++i) {
    s.gt.push_back(seq.T_world_camera(i));
    s.stamps.push_back(i / 30.0);
    s.depth.push_back(r.render(seq.scene_at(i), s.gt.back(), static_cast<std::uint64_t>(i)).depth);
  }
  return s;
}
#endif

/// The first `frames` frames (all when <= 0) of a TUM-layout folder with ground truth.
/// depth_gain scales every depth value, focal_px > 0 replaces fx and fy. False when the
/// folder is absent or unreadable, or a frame has no ground-truth pose.
inline bool tum_depth_sequence(const std::string& dir, const std::string& name, int frames,
                               const io::TumOptions& options, DepthSequence& s, double depth_gain = 1.0,
                               double focal_px = 0.0) {
  io::TumReader reader;
  if (!std::filesystem::exists(dir) || !reader.open(dir, options).ok) return false;
  s.name = name;
  for (std::size_t i = 0; i < reader.size() && (frames <= 0 || static_cast<int>(i) < frames); ++i) {
    auto f = reader.load(i);
    if (!f.ok || !f.frame.T_world_camera_gt) return false;
    s.k = f.frame.depth_camera;
    if (focal_px > 0) s.k.fx = s.k.fy = focal_px;
    s.depth.push_back(depth_gain == 1.0 ? f.frame.depth : cv::Mat(f.frame.depth * depth_gain));
    s.gt.push_back(*f.frame.T_world_camera_gt);
    s.stamps.push_back(f.frame.stamp_s);
  }
  return s.depth.size() > 1;
}

/// ATE of `est` against the sequence's ground truth (the first est.size() frames).
inline eval::AteResult depth_sequence_ate(const DepthSequence& s, const std::vector<Eigen::Isometry3d>& est,
                                          eval::Alignment alignment = eval::AteOptions{}.alignment) {
  std::vector<eval::TimedPose> gt, es;
  for (std::size_t i = 0; i < est.size(); ++i) {
    gt.push_back({s.stamps[i], s.gt[i]});
    es.push_back({s.stamps[i], est[i]});
  }
  eval::AteOptions o;
  o.alignment = alignment;
  return eval::evaluate_ate(gt, es, o);
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

}  // namespace rgbdflow::bench
