// Depth tracking benchmark: mapping::DepthTracker with each reference (frame, keyframe,
// model) on the same frames, ATE RMSE after rigid alignment and thread-CPU time per
// frame side by side, in one run.
//
//   bench_depth_tracking [--data DIR] [--only NAME] [--refs model,keyframe,frame]
//                        [--frames N] [--threads N] [--oracle [--poses FILE]] [--trace]
//
// Sequences: the synthetic corridor and room (depth <= 3 m), ../shared/data/kitchen-50
// and kitchen-300 (depth <= 3 m, as examples/depth_tracking_tum.yaml; skipped if absent).
// Every tracker starts at the first frame's ground truth (anchor: ground_truth).
// Times are CPU time of the calling thread with TBB limited to --threads (default 1:
// then all work runs on that thread, so the figure is the whole per-frame cost).
// --oracle: per frame, the model reference alone against a TSDF fused at the ground-truth
// poses of the frames before (ray-cast at the previous frame's ground truth): the error
// of one alignment without drift feeding back, and the ray-cast's own CPU time.
// --poses FILE (TUM trajectory, e.g. an output's trajectory_final.txt; with --only): the
// same with the model fused at those poses and the error against them: how well a
// trajectory agrees with the depth it was made from (the ground truth's own figure is
// the run without --poses).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "depth_sequence.hpp"
#include "rgbdflow/depth_tracking/depth_tracker.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"

using namespace rgbdflow;
using namespace rgbdflow::mapping;

namespace {

using Sequence = bench::DepthSequence;
using bench::mean;
using bench::median;

/// ATE RMSE [mm]; with_scale: after a similarity alignment (the scale in *scale).
double ate_mm(const Sequence& s, const std::vector<Eigen::Isometry3d>& est, bool with_scale = false,
              double* scale = nullptr) {
  const auto r =
      bench::depth_sequence_ate(s, est, with_scale ? eval::Alignment::kSimilarity : eval::Alignment::kRigid);
  if (scale) *scale = r.T_gt_est.scale;
  return r.ok ? r.stats.rmse * 1e3 : -1;
}

struct Args {
  std::string data =
      std::getenv("RGBDFLOW_TEST_DATA") ? std::getenv("RGBDFLOW_TEST_DATA") : "/work/shared/data";
  std::string only;
  std::vector<TrackReference> refs = {TrackReference::kFrame, TrackReference::kKeyframe,
                                      TrackReference::kModel};
  int frames = 0;
  int threads = 1;
  bool oracle = false;
  std::string poses;  ///< --poses: the oracle's poses instead of the ground truth
  bool trace = false;
  TrackerOptions tracker;    ///< --set name=value changes these
  double depth_gain = 1.0;   ///< --depth-gain: real depth multiplied by this (calibration check)
  double focal_px = 0;       ///< --focal: fx = fy of the real sequences (0: the camera file's)
  double depth_max_m = 3.0;  ///< --depth-max: the real sequences' depth cut (the example graph's)
};

// --set name=value: the tracker options a benchmark run may vary.
bool set_option(TrackerOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  if (k == "model_level")
    o.model_level = static_cast<int>(v);
  else if (k == "model_voxel_m")
    o.model_voxel_m = v;
  else if (k == "model_truncation_m")
    o.model_truncation_m = v;
  else if (k == "model_max_weight")
    o.model_max_weight = static_cast<float>(v);
  else if (k == "levels")
    o.icp.levels = static_cast<int>(v);
  else if (k == "finest_stride")
    o.icp.finest_stride = static_cast<int>(v);
  else if (k == "max_distance_m")
    o.icp.max_distance_m = v;
  else if (k == "kernel_m")
    o.icp.kernel_m = v;
  else if (k == "max_correction_m")
    o.max_correction_m = v;
  else if (k == "stop")
    o.icp.stop_rotation_rad = o.icp.stop_translation_m = v;
  else if (k == "min_normal_cos")
    o.icp.min_normal_cos = v;
  else if (k == "noise_weighting")
    o.icp.noise_weighting = v != 0;
  else if (k == "kernel")
    o.icp.kernel = v == 0 ? RobustKernel::kNone : v == 1 ? RobustKernel::kHuber : RobustKernel::kTukey;
  else if (k == "iterations") {
    o.icp.iterations.clear();
    for (const char* p = kv.c_str() + eq + 1; *p;) {
      o.icp.iterations.push_back(std::atoi(p));
      while (*p && *p != ',') ++p;
      if (*p == ',') ++p;
    }
  } else {
    return false;
  }
  return true;
}

struct Row {
  double ate_mm = 0, ate_sim_mm = 0, scale = 1, ms_median = 0, ms_mean = 0, ms_max = 0;
  std::string counts;
  std::int64_t fallbacks = 0;
};

Row track(const Sequence& s, TrackReference ref, const Args& a) {
  TrackerOptions o = a.tracker;
  o.reference = ref;
  DepthTracker tracker(o);
  std::vector<Eigen::Isometry3d> est;
  std::vector<double> ms;
  for (std::size_t i = 0; i < s.depth.size(); ++i) {
    const double t0 = bench::thread_cpu_ms();
    const TrackResult r = tracker.track(s.depth[i], s.k, s.gt[0]);
    if (i > 0) ms.push_back(bench::thread_cpu_ms() - t0);
    est.push_back(r.T_world_camera);
    if (a.trace) {
      const Eigen::Isometry3d e = s.gt[i].inverse() * r.T_world_camera;
      std::printf("  %s %s %zu: err %.1f mm / %.2f deg, share %.2f rms %.2f mm cond %.2e, %s\n",
                  s.name.c_str(), track_reference_name(ref), i, e.translation().norm() * 1e3,
                  Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI, r.icp.inlier_share, r.icp.rms_m * 1e3,
                  r.icp.condition, r.status.c_str());
    }
  }
  Row row;
  row.ate_mm = ate_mm(s, est);
  row.ate_sim_mm = ate_mm(s, est, true, &row.scale);
  row.ms_median = median(ms);
  row.ms_mean = mean(ms);
  row.ms_max = ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end());
  row.counts = tracker.counts().summary();
  row.fallbacks = tracker.counts().fallbacks();
  return row;
}

// One alignment per frame against a model fused at ground truth: no drift feeds back.
void oracle(const Sequence& seq, const Args& a) {
  Sequence s = seq;
  if (!a.poses.empty()) {  // the poses of a trajectory file, by timestamp
    const io::TrajectoryReadResult t = io::read_tum_trajectory(a.poses);
    if (!t.ok) {
      std::fprintf(stderr, "%s\n", t.error.c_str());
      std::exit(2);
    }
    std::vector<double> stamps;
    for (const auto& p : t.poses) stamps.push_back(p.stamp_s);
    const auto pairs = io::associate(s.stamps, stamps, 0, 0.02);
    if (pairs.size() != s.depth.size()) {
      std::fprintf(stderr, "%s: %zu of the %zu frames of %s have a pose\n", a.poses.c_str(), pairs.size(),
                   s.depth.size(), s.name.c_str());
      std::exit(2);
    }
    for (const auto& [i, j] : pairs) s.gt[i] = t.poses[j].T_world_camera;
  }
  const TrackerOptions& to = a.tracker;
  vdb::TsdfOptions t;
  t.voxel_m = to.model_voxel_m;
  t.truncation_m = to.model_truncation_m;
  t.depth_min_m = to.icp.min_depth_m;
  t.depth_max_m = to.model_depth_max_m;
  t.max_weight = to.model_max_weight;
  t.color = false;
  t.weight_falloff = false;
  vdb::TsdfVolume model(t);
  std::vector<double> cast_ms, icp_ms, err_mm, err_deg;
  DepthPyramid cur, view, prev;
  std::vector<double> dz_med, dz_mean, f2f_mm;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  const int L = to.model_level;
  const auto uL = static_cast<std::size_t>(L);
  for (std::size_t i = 0; i < s.depth.size(); ++i) {
    if (i > 0) {
      vdb::RaycastOptions ro;
      ro.min_depth_m = to.icp.min_depth_m;
      ro.max_depth_m = to.model_depth_max_m;
      build_pyramid(s.depth[i], s.k, to.icp, cur);
      const PinholeCamera& kl = cur.levels[uL].camera;
      ro.start_hint = cur.depth[uL];
      ro.hint_margin_m = to.max_correction_m + 2 * to.model_truncation_m;
      ro.hinted_only = true;
      const double t0 = bench::thread_cpu_ms();
      const vdb::RaycastResult r = model.raycast(s.gt[i - 1], kl, ro);
      const double t1 = bench::thread_cpu_ms();
      IcpOptions vo = to.icp;
      vo.levels -= L;
      build_pyramid(r.depth, kl, vo, view);
      DepthLevel& l0 = view.levels[0];
      for (int v = 0; v < kl.height; ++v)
        for (int u = 0; u < kl.width; ++u) {
          const cv::Vec3f n = r.normals.at<cv::Vec3f>(v, u);
          l0.normals[static_cast<std::size_t>(v) * kl.width + u] = Eigen::Vector3f(n[0], n[1], n[2]);
        }
      const IcpResult icp = align_projective(cur, view, Eigen::Isometry3d::Identity(), to.icp, L);
      const double t2 = bench::thread_cpu_ms();
      // The ray-cast against the previous frame's own depth (both at its ground truth).
      std::vector<double> dz;
      const cv::Mat& dprev = prev.depth[uL];
      for (int v = 0; v < kl.height; ++v)
        for (int u = 0; u < kl.width; ++u) {
          const float zr = r.depth.at<float>(v, u), zf = dprev.at<float>(v, u);
          if (zr > 0 && zf > 0 && std::abs(zr - zf) < 0.05) dz.push_back((zr - zf) * 1e3);
        }
      dz_med.push_back(median(dz));
      dz_mean.push_back(mean(dz));
      const IcpResult f2f = align_projective(cur, prev, Eigen::Isometry3d::Identity(), to.icp);
      const Eigen::Isometry3d ef = s.gt[i].inverse() * (s.gt[i - 1] * f2f.T_ref_cur);
      f2f_mm.push_back(ef.translation().norm() * 1e3);
      cast_ms.push_back(t1 - t0);
      icp_ms.push_back(t2 - t1);
      const Eigen::Isometry3d e = s.gt[i].inverse() * (s.gt[i - 1] * icp.T_ref_cur);
      err_mm.push_back(e.translation().norm() * 1e3);
      err_deg.push_back(Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI);
      bias += e.translation() * 1e3;
      if (a.trace)
        std::printf(
            "  oracle %s %zu: err %.2f mm / %.3f deg (%.2f %.2f %.2f), hits %lld, share %.2f, cast-depth "
            "%.2f "
            "mm median, f2f err %.2f mm\n",
            s.name.c_str(), i, err_mm.back(), err_deg.back(), e.translation().x() * 1e3,
            e.translation().y() * 1e3, e.translation().z() * 1e3, static_cast<long long>(r.hit_pixels),
            icp.inlier_share, dz_med.back(), f2f_mm.back());
    }
    build_pyramid(s.depth[i], s.k, to.icp, prev);
    vdb::DepthObservation obs;
    obs.depth = s.depth[i];
    obs.depth_camera = s.k;
    obs.T_world_camera = s.gt[i];
    model.integrate(obs);
  }
  bias /= static_cast<double>(std::max<std::size_t>(1, err_mm.size()));
  std::printf(
      "| %s | oracle (model at %s) | ray-cast %.1f ms median | ICP %.1f ms | error %.2f mm mean, "
      "%.2f "
      "median, %.2f max; %.3f deg mean | mean error vector (%.2f, %.2f, %.2f) mm |\n",
      s.name.c_str(), a.poses.empty() ? "ground truth" : a.poses.c_str(), median(cast_ms), median(icp_ms),
      mean(err_mm), median(err_mm), err_mm.empty() ? 0 : *std::max_element(err_mm.begin(), err_mm.end()),
      mean(err_deg), bias.x(), bias.y(), bias.z());
  std::printf(
      "| %s | ray-cast depth - previous frame's depth | %.2f mm median of medians, %.2f mm mean | "
      "frame-to-frame "
      "error %.2f mm mean |\n",
      s.name.c_str(), median(dz_med), mean(dz_mean), mean(f2f_mm));
}

void run(const Sequence& s, const Args& a) {
  if (!a.only.empty() && s.name != a.only) return;
  if (a.oracle) {
    oracle(s, a);
    return;
  }
  for (const auto ref : a.refs) {
    const Row r = track(s, ref, a);
    std::printf("| %s | %zu | %s | %.1f | %.1f (%.4f) | %.1f | %.1f | %.1f | %lld | %s |\n", s.name.c_str(),
                s.depth.size(), track_reference_name(ref), r.ate_mm, r.ate_sim_mm, r.scale, r.ms_median,
                r.ms_mean, r.ms_max, static_cast<long long>(r.fallbacks), r.counts.c_str());
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has = i + 1 < argc;
    if (k == "--data" && has)
      a.data = argv[++i];
    else if (k == "--only" && has)
      a.only = argv[++i];
    else if (k == "--frames" && has)
      a.frames = std::atoi(argv[++i]);
    else if (k == "--threads" && has)
      a.threads = std::max(1, std::atoi(argv[++i]));
    else if (k == "--oracle")
      a.oracle = true;
    else if (k == "--poses" && has)
      a.poses = argv[++i];
    else if (k == "--trace")
      a.trace = true;
    else if (k == "--depth-gain" && has)
      a.depth_gain = std::atof(argv[++i]);
    else if (k == "--focal" && has)
      a.focal_px = std::atof(argv[++i]);
    else if (k == "--depth-max" && has)
      a.depth_max_m = std::atof(argv[++i]);
    else if (k == "--set" && has && set_option(a.tracker, argv[i + 1]))
      ++i;
    else if (k == "--refs" && has) {
      a.refs.clear();
      std::string list = std::string(argv[++i]) + ",";
      for (std::size_t b = 0, e; (e = list.find(',', b)) != std::string::npos; b = e + 1)
        for (const auto& [name, ref] : track_reference_names())
          if (list.substr(b, e - b) == name) a.refs.push_back(ref);
    } else {
      std::fprintf(stderr, "unknown or incomplete argument: %s\n", k.c_str());
      return 2;
    }
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(a.threads));
  std::printf("# Depth tracking: ATE RMSE (rigid alignment) and thread-CPU ms per frame, TBB threads %d\n\n",
              a.threads);
  if (!a.oracle) {
    std::printf(
        "| sequence | frames | reference | ATE mm | ATE mm, similarity (scale) | ms/frame median | mean | "
        "max | "
        "fallbacks | counts |\n");
    std::printf("|---|---:|---|---:|---:|---:|---:|---:|---:|---|\n");
  }
#ifdef RGBDFLOW_HAVE_SYNTH
  if (a.only.empty() || a.only == "corridor")
    run(bench::synth_depth_sequence(synth::SceneKind::kCorridor, a.frames), a);
  if (a.only.empty() || a.only == "room")
    run(bench::synth_depth_sequence(synth::SceneKind::kRoom, a.frames), a);
#endif
  for (const char* name : {"kitchen-50", "kitchen-300"}) {
    if (!a.only.empty() && a.only != name) continue;
    Sequence k;
    io::TumOptions to;
    to.depth_max_m = a.depth_max_m;
    if (bench::tum_depth_sequence(a.data + "/" + name, name, a.frames, to, k, a.depth_gain, a.focal_px))
      run(k, a);
    else
      std::printf("| %s | (not found under %s: skipped) |\n", name, a.data.c_str());
  }
  return 0;
}
