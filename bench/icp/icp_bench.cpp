// ICP benchmark: the projective point-to-plane ICP of the icp node against PCL's
// point-to-plane ICP (IterativeClosestPointWithNormals) and GICP on the same
// consecutive-frame pairs: ms per pair and error against ground truth, side by side,
// plus the ATE of the chained trajectories (frame-to-frame and keyframe modes).
//
//   bench_mapping_icp [--pcl-pairs N] [--pairs N] [--data DIR]
//
// Sequences: a rendered box room (algo/depth_tracking/tests/box_scene.hpp, Kinect-like noise),
// the synthetic corridor (depth <= 3 m), ../shared/data/kitchen-50 (skipped if absent).
// Single thread. Times: projective = pyramid of the new frame + alignment; PCL =
// voxel downsampling + kd-trees + registration (normals given from the pyramid).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "box_scene.hpp"
#include "depth_sequence.hpp"
#include "rgbdflow/depth_tracking/pcl_registration.hpp"
#include "rgbdflow/depth_tracking/projective_icp.hpp"

using namespace rgbdflow;
using namespace rgbdflow::mapping;

namespace {

using Sequence = bench::DepthSequence;
using bench::mean;
using bench::median;

Sequence box_sequence(int frames) {
  Sequence s{"box-room", test::vga(), {}, {}, {}};
  const test::BoxScene scene;
  for (int i = 0; i < frames; ++i) {
    const double a = 0.05 * i;
    const Eigen::Isometry3d T = test::pose(0.02 * std::sin(a), 0.25 * std::sin(0.5 * a), 0.01 * i * 0.1,
                                           0.6 * std::sin(0.3 * a), 0.05 * std::sin(a), 0.01 * i);
    s.gt.push_back(T);
    s.stamps.push_back(i / 30.0);
    // Kinect-like noise sigma ~ 0.0019 z^2 (the renderer scales noise_m by z^2).
    s.depth.push_back(test::render_depth(scene, T, s.k, 0.0019, static_cast<unsigned>(i + 1), 3.0));
  }
  return s;
}

struct Stats {
  std::vector<double> ms, t_mm, r_deg, share;
  int failures = 0;
  void add(double m, const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth, bool ok, double sh = 0) {
    ms.push_back(m);
    share.push_back(sh);
    t_mm.push_back((est.translation() - truth.translation()).norm() * 1e3);
    r_deg.push_back(Eigen::AngleAxisd(est.linear().transpose() * truth.linear()).angle() * 180.0 / M_PI);
    if (!ok) ++failures;
  }
};

double ate_rmse(const Sequence& s, const std::vector<Eigen::Isometry3d>& est) {
  const auto r = bench::depth_sequence_ate(s, est);
  if (!r.ok) std::printf("(ATE: %s)\n", r.error.c_str());
  return r.ok ? r.stats.rmse : -1;
}

// Chained projective trajectory (frame-to-frame or keyframe), as the icp node runs it.
std::vector<Eigen::Isometry3d> chain(const Sequence& s, const IcpOptions& o, bool keyframes,
                                     double* ms_per_frame) {
  std::vector<Eigen::Isometry3d> out{s.gt[0]};
  DepthPyramid ref = build_pyramid(s.depth[0], s.k, o), cur;
  Eigen::Isometry3d T_world_ref = s.gt[0], velocity = Eigen::Isometry3d::Identity();
  double total = 0;
  for (std::size_t i = 1; i < s.depth.size(); ++i) {
    const double t0 = bench::thread_cpu_ms();
    build_pyramid(s.depth[i], s.k, o, cur);  // buffers reused, as in the icp node
    const Eigen::Isometry3d guess = T_world_ref.inverse() * out.back() * velocity;
    const IcpResult r = align_projective(cur, ref, guess, o);
    total += bench::thread_cpu_ms() - t0;
    if (std::getenv("ICP_BENCH_TRACE"))
      std::printf(
          "frame %zu valid %d share %.2f iters %d status %s err %.1f mm\n", i, r.valid, r.inlier_share,
          r.iterations, r.status.c_str(),
          ((T_world_ref * (r.valid ? r.T_ref_cur : guess)).translation() - s.gt[i].translation()).norm() *
              1e3);
    Eigen::Isometry3d T = T_world_ref * (r.valid ? r.T_ref_cur : guess);
    T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();    // as the icp node
    velocity = r.valid ? out.back().inverse() * T : Eigen::Isometry3d::Identity();  // as the icp node
    out.push_back(T);
    const Eigen::Isometry3d rel = T_world_ref.inverse() * T;
    if (!keyframes || rel.translation().norm() > 0.1 ||
        Eigen::AngleAxisd(rel.linear()).angle() > 5 * M_PI / 180 || r.inlier_share < 0.6) {
      std::swap(ref, cur);
      T_world_ref = T;
    }
  }
  if (ms_per_frame) *ms_per_frame = total / static_cast<double>(s.depth.size() - 1);
  return out;
}

IcpOptions g_icp;
std::string g_only;

void run(const Sequence& s, int pcl_pairs) {
  if (!g_only.empty() && s.name != g_only) return;
  const IcpOptions o = g_icp;
  std::vector<DepthPyramid> pyr;
  for (const auto& d : s.depth) pyr.push_back(build_pyramid(d, s.k, o));
  Stats proj, p2pl, gicp_stock, gicp_fast;
  DepthPyramid cur = build_pyramid(s.depth[0], s.k, o);
  for (std::size_t i = 1; i < s.depth.size(); ++i) {
    const Eigen::Isometry3d truth = s.gt[i - 1].inverse() * s.gt[i];
    {
      const double t0 = bench::thread_cpu_ms();
      build_pyramid(s.depth[i], s.k, o, cur);  // buffers reused, as in the icp node
      const IcpResult r = align_projective(cur, pyr[i - 1], Eigen::Isometry3d::Identity(), o);
      proj.add(bench::thread_cpu_ms() - t0, r.T_ref_cur, truth, r.valid, r.inlier_share);
    }
    if (static_cast<int>(i) > pcl_pairs) continue;
    const auto& src = pyr[i].levels[0];
    const auto& dst = pyr[i - 1].levels[0];
    PclRegistrationOptions po;
    po.voxel_m = 0.02;
    po.max_correspondence_m = 0.1;
    const auto time_pcl = [&](PclRegistrationOptions::Method m, bool fast, Stats& st) {
      po.method = m;
      po.fast_search = fast;
      const double t0 = bench::thread_cpu_ms();
      const auto r = pcl_register({&src.vertices, &src.normals}, {&dst.vertices, &dst.normals},
                                  Eigen::Isometry3d::Identity(), po);
      st.add(bench::thread_cpu_ms() - t0, r.T_target_source, truth, r.valid);
    };
    time_pcl(PclRegistrationOptions::Method::kPointToPlane, false, p2pl);
    time_pcl(PclRegistrationOptions::Method::kGicp, false, gicp_stock);
    time_pcl(PclRegistrationOptions::Method::kGicp, true, gicp_fast);
  }
  const double base = median(proj.ms);
  std::printf("\n## %s: %zu frames, %dx%d, pairs of consecutive frames from identity\n\n", s.name.c_str(),
              s.depth.size(), s.k.width, s.k.height);
  std::printf(
      "| method | pairs | ms/pair median | ms/pair mean | x projective | trans err mm mean / median | rot "
      "err deg mean / median | failed |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  const auto row = [&](const char* name, const Stats& st) {
    if (st.ms.empty()) return;
    std::printf("| %s | %zu | %.2f | %.2f | %.1f | %.2f / %.2f | %.3f / %.3f | %d |\n", name, st.ms.size(),
                median(st.ms), mean(st.ms), median(st.ms) / base, mean(st.t_mm), median(st.t_mm),
                mean(st.r_deg), median(st.r_deg), st.failures);
  };
  row("rgbdflow projective point-to-plane (3 levels, stride 2)", proj);
  row("PCL IterativeClosestPointWithNormals, 2 cm voxels (stock FLANN)", p2pl);
  row("PCL GICP, 2 cm voxels (stock FLANN)", gicp_stock);
  row("PCL GICP, 2 cm voxels (plain kd-tree, icp node option)", gicp_fast);
  double ms_f2f = 0, ms_kf = 0;
  const auto f2f = chain(s, o, false, &ms_f2f);
  const auto kf = chain(s, o, true, &ms_kf);
  std::printf("\nprojective: mean inlier share %.2f, worst pair %.1f mm\n", mean(proj.share),
              *std::max_element(proj.t_mm.begin(), proj.t_mm.end()));
  std::printf(
      "\nChained projective trajectory ATE RMSE (rigid Horn alignment): frame-to-frame %.2f mm (%.2f "
      "ms/frame), "
      "keyframe %.2f mm (%.2f ms/frame)\n",
      ate_rmse(s, f2f) * 1e3, ms_f2f, ate_rmse(s, kf) * 1e3, ms_kf);
}

}  // namespace

int main(int argc, char** argv) {
  int pcl_pairs = 10, pairs = 60;
  std::string data =
      std::getenv("RGBDFLOW_TEST_DATA") ? std::getenv("RGBDFLOW_TEST_DATA") : "/work/shared/data";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--pcl-pairs") pcl_pairs = std::atoi(argv[i + 1]);
    if (a == "--pairs") pairs = std::atoi(argv[i + 1]);
    if (a == "--data") data = argv[i + 1];
    if (a == "--levels") g_icp.levels = std::atoi(argv[i + 1]);
    if (a == "--stride") g_icp.finest_stride = std::atoi(argv[i + 1]);
    if (a == "--iters") {  // e.g. 4,6,10 (finest first)
      g_icp.iterations.clear();
      for (const char* p = argv[i + 1]; *p;) {
        g_icp.iterations.push_back(std::atoi(p));
        while (*p && *p != ',') ++p;
        if (*p == ',') ++p;
      }
    }
    if (a == "--fine-normals") g_icp.fine_normals_from_coarse = std::atoi(argv[i + 1]) == 0;
    if (a == "--only") g_only = argv[i + 1];
    if (a == "--stop") g_icp.stop_rotation_rad = g_icp.stop_translation_m = std::atof(argv[i + 1]);
  }
  std::printf(
      "# ICP: rgbdflow projective vs PCL 1.13 (thread CPU time, single thread; PCL on the first %d pairs)\n",
      pcl_pairs);
  run(box_sequence(pairs + 1), pcl_pairs);
#ifdef RGBDFLOW_HAVE_SYNTH
  run(bench::synth_depth_sequence(synth::SceneKind::kCorridor, pairs + 1), pcl_pairs);
  run(bench::synth_depth_sequence(synth::SceneKind::kRoom, pairs + 1), pcl_pairs);
#endif
  Sequence k;
  if (bench::tum_depth_sequence(data + "/kitchen-50", "kitchen-50", pairs + 1, io::TumOptions{}, k))
    run(k, pcl_pairs);
  else
    std::printf("\n(kitchen-50 not found under %s: skipped)\n", data.c_str());
  return 0;
}
