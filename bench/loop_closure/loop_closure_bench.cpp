// Loop closure on real frames against the ground truth: LoopDetector (default options)
// over every N-th frame of a TUM-layout sequence as keyframes; for every candidate it
// verified (several per keyframe may pass; the closure is the one with the most ICP
// inliers), the RANSAC and the ICP motion against the ground-truth relative pose, and
// where projective ICP of the same two depth images converges when started at the
// ground truth (how far the depth data's own optimum lies from the ground truth); the
// CPU time per keyframe.
//
//   bench_loop_closure [--data ../shared/data/kitchen-300] [--every 10] [--set name=value]...
//   (--set: min_gap_frames, max_candidates, min_score, min_inliers, inlier_m,
//    max_correction_m, max_correction_deg, support_m)
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "rgbdflow/depth_tracking/projective_icp.hpp"
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/io/tum_dataset.hpp"
#include "rgbdflow/loop_closure/loop_detector.hpp"

using namespace rgbdflow;

namespace {

struct Error {
  double mm = 0, deg = 0;
};
Error error(const Eigen::Isometry3d& truth, const Eigen::Isometry3d& T) {
  const Eigen::Isometry3d e = truth.inverse() * T;
  return {e.translation().norm() * 1e3, Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI};
}

bool set_option(loop::LoopOptions& o, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  const std::map<std::string, double*> d = {{"inlier_m", &o.inlier_m},
                                            {"max_correction_m", &o.max_correction_m},
                                            {"max_correction_deg", &o.max_correction_deg},
                                            {"support_m", &o.support_m}};
  const std::map<std::string, int*> i = {{"min_gap_frames", &o.min_gap_frames},
                                         {"max_candidates", &o.max_candidates},
                                         {"min_score", &o.min_score},
                                         {"min_inliers", &o.min_inliers}};
  if (const auto it = d.find(k); it != d.end()) return *it->second = v, true;
  if (const auto it = i.find(k); it != i.end()) return *it->second = static_cast<int>(v), true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = "../shared/data/kitchen-300";
  int every = 10;
  loop::LoopOptions options;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a], v = argv[a + 1];
    if (k == "--data") {
      data = v;
    } else if (k == "--every") {
      every = std::max(1, std::atoi(v.c_str()));
    } else if (k != "--set" || !set_option(options, v)) {
      std::fprintf(stderr, "unknown argument %s %s\n", k.c_str(), v.c_str());
      return 2;
    }
  }
  io::TumReader reader;
  io::TumOptions to;
  to.depth_max_m = 3.0;  // as examples/enhanced_rgbd_mapping_tum.yaml
  if (const auto r = reader.open(data, to); !r.ok) {
    std::printf("(%s: %s: skipped)\n", data.c_str(), r.error.c_str());
    return 0;
  }
  const colour::SiftDetector sift({});
  loop::LoopDetector detector(options);
  const mapping::IcpOptions icp;  // the depth tracker's defaults, full resolution
  std::map<std::uint64_t, std::shared_ptr<const RgbdFrame>> frames;
  std::printf("# Loop closure against the ground truth (%s, every %d-th frame a keyframe)\n\n", data.c_str(),
              every);
  std::printf(
      "| keyframes | ground truth: mm / deg apart | verdict | RANSAC vs truth mm / deg | ICP vs truth mm / "
      "deg | "
      "ICP from the truth: moves mm / deg |\n|---|---:|---|---:|---:|---:|\n");
  Error sum_icp, sum_from_truth;
  int verified = 0, with_truth = 0;
  for (std::size_t i = 0; i < reader.size(); i += static_cast<std::size_t>(every)) {
    auto loaded = reader.load(i);
    if (!loaded.ok) {
      std::fprintf(stderr, "frame %zu: %s\n", i, loaded.error.c_str());
      return 1;
    }
    loaded.frame.index = i;
    auto frame = std::make_shared<const RgbdFrame>(std::move(loaded.frame));
    frames[i] = frame;
    colour::SiftResult d = sift.detect(frame->color);
    Features f;
    f.keypoints = std::move(d.keypoints);
    f.descriptors = d.descriptors;
    f.camera = frame->color_camera;
    f.seq = i;
    f.frame = frame;
    const loop::LoopResult r = detector.add(f);
    for (const auto& c : r.candidates) {
      const auto& ref = frames.at(c.ref_seq);
      if (!ref->T_world_camera_gt || !frame->T_world_camera_gt) continue;
      const Eigen::Isometry3d truth = ref->T_world_camera_gt->inverse() * *frame->T_world_camera_gt;
      const Error apart = error(Eigen::Isometry3d::Identity(), truth);
      const bool reached_ransac = c.ransac_inliers >= options.min_inliers, reached_icp = c.icp_inliers > 0;
      Error e_t;
      if (reached_icp)  // where the depth data's own optimum lies
        e_t = error(truth, mapping::align_projective(
                               mapping::build_pyramid(frame->depth, frame->depth_camera, icp),
                               mapping::build_pyramid(ref->depth, ref->depth_camera, icp), truth, icp)
                               .T_ref_cur);
      const Error e_r = error(truth, c.T_ransac), e_i = error(truth, c.T_icp);
      char from_truth[48] = "-";
      if (reached_icp) std::snprintf(from_truth, sizeof from_truth, "%.1f / %.2f", e_t.mm, e_t.deg);
      char ransac[48] = "-", icp_cell[48] = "-";
      if (reached_ransac) std::snprintf(ransac, sizeof ransac, "%.1f / %.2f", e_r.mm, e_r.deg);
      if (reached_icp) std::snprintf(icp_cell, sizeof icp_cell, "%.1f / %.2f", e_i.mm, e_i.deg);
      std::printf("| %llu -> %zu | %.0f / %.1f | %s | %s | %s | %s |\n",
                  static_cast<unsigned long long>(c.ref_seq), i, apart.mm, apart.deg,
                  c.refused.empty() ? "verified" : c.refused.c_str(), ransac, icp_cell, from_truth);
      if (c.refused.empty()) {
        ++verified;
        sum_icp.mm += e_i.mm;
        sum_icp.deg += e_i.deg;
      }
      if (reached_icp) {
        ++with_truth;
        sum_from_truth.mm += e_t.mm;
        sum_from_truth.deg += e_t.deg;
      }
    }
  }
  const loop::LoopCounts& n = detector.counts();
  std::printf("\n%s\n", n.summary().c_str());
  if (verified > 0)
    std::printf("verified candidates against the truth: mean %.1f mm / %.2f deg over %d\n",
                sum_icp.mm / verified, sum_icp.deg / verified, verified);
  if (with_truth > 0)
    std::printf(
        "ICP started at the truth moves a mean %.1f mm / %.2f deg (the same %d pairs that reached ICP)\n",
        sum_from_truth.mm / with_truth, sum_from_truth.deg / with_truth, with_truth);
  return 0;
}
