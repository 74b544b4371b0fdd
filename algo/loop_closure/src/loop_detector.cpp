// Loop closure detection and metric verification between keyframes (loop_detector.hpp).
#include "rgbdflow/loop_closure/loop_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/features/matching.hpp"
#include "rgbdflow/rigid/besl.hpp"
#include "rgbdflow/rigid/rigid_ransac.hpp"
#include "rgbdflow/sfm/depth_lookup.hpp"

namespace rgbdflow::loop {

struct LoopDetector::Keyframe {
  std::uint64_t seq = 0;
  cv::Mat descriptors;                  ///< CV_32F, keypoints with depth only
  std::vector<Eigen::Vector3d> points;  ///< their back-projected depth, depth camera frame [m]
  cv::Mat score_descriptors;            ///< the score_keypoints strongest of those
  cv::Mat depth;                        ///< CV_32F [m] at depth_scale
  PinholeCamera camera;                 ///< of `depth`
  [[nodiscard]] std::size_t bytes() const {
    return descriptors.total() * descriptors.elemSize() + points.size() * sizeof(Eigen::Vector3d) +
           score_descriptors.total() * score_descriptors.elemSize() + depth.total() * depth.elemSize();
  }
};

namespace {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double angle_deg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180 / M_PI; }

colour::MatchOptions match_options(const LoopOptions& o) {
  colour::MatchOptions m;
  m.kd_trees = o.kd_trees;
  m.checks = o.checks;
  m.ratio = o.ratio;
  m.mutual = false;
  return m;
}

// Ratio-test matches of `query` rows against `index`: (query row, index row), one per
// index row (the closest query wins; ties by the lower query row).
std::vector<std::pair<int, int>> ratio_matches(const colour::DescriptorIndex& index, const cv::Mat& query,
                                               double ratio) {
  std::map<int, std::pair<float, int>> best;  // index row -> (distance, query row)
  for (const auto& nn : index.knn(query, 2)) {
    if (nn.empty() || (nn.size() >= 2 && !(nn[0].distance < static_cast<float>(ratio) * nn[1].distance)))
      continue;
    const auto it = best.find(nn[0].trainIdx);
    if (it == best.end() || nn[0].distance < it->second.first)
      best[nn[0].trainIdx] = {nn[0].distance, nn[0].queryIdx};
  }
  std::vector<std::pair<int, int>> out;
  out.reserve(best.size());
  for (const auto& [train, dq] : best) out.emplace_back(dq.second, train);
  std::sort(out.begin(), out.end());
  return out;
}

// Second principal standard deviation of the selected points [m].
double spread(const std::vector<Eigen::Vector3d>& p, const std::vector<int>& idx) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(mapping::point_scatter(p, idx),
                                                          Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()[1]));
}

}  // namespace

std::string LoopCounts::summary() const {
  std::string s = "loop closure: " + std::to_string(keyframes) + " keyframes (" +
                  std::to_string(keyframes_without_depth) + " without depth, " +
                  std::to_string(without_candidate) + " without a candidate), " + std::to_string(verified) +
                  " candidates verified, " + std::to_string(loops) + " loops; refused:";
  if (refused.empty()) s += " none";
  bool first = true;
  for (const auto& [why, n] : refused) {
    s += (first ? " " : ", ") + why + " " + std::to_string(n);
    first = false;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "; CPU %.1f ms per keyframe (max %.1f); %.1f MB kept",
                keyframes > 0 ? cpu_ms_total / keyframes : 0.0, cpu_ms_max,
                static_cast<double>(stored_bytes) / 1e6);
  return s + buf;
}

LoopDetector::LoopDetector(const LoopOptions& options) : options_(options) {
  if (options_.depth_scale <= 0 || options_.depth_scale > 1)
    throw std::invalid_argument("LoopDetector: depth_scale must be in (0, 1]");
  icp_.levels = 3;
  icp_.iterations = {10, 10, 10};
  icp_.finest_stride = 1;
  icp_.min_depth_m = options_.min_depth_m;
  icp_.max_depth_m = options_.max_depth_m;
  icp_.min_inlier_share = options_.icp_min_inlier_share;
}

LoopDetector::~LoopDetector() = default;

LoopResult LoopDetector::add(const Features& f) {
  const double t0 = thread_cpu_ms();
  LoopResult res;
  res.cur_seq = f.seq;
  ++counts_.keyframes;
  auto kf = std::make_unique<Keyframe>();
  kf->seq = f.seq;
  const auto depth =
      f.frame ? colour::colour_depth(f.frame.get(), {options_.min_depth_m, options_.max_depth_m, 0.05})
              : std::nullopt;
  if (!depth || f.descriptors.rows != static_cast<int>(f.keypoints.size())) {
    ++counts_.keyframes_without_depth;
    res.status = "keyframe without depth";
    return res;
  }
  // Keypoints with depth, strongest first (the score subset is the head).
  std::vector<std::pair<float, int>> order;
  std::vector<Eigen::Vector3d> pts(f.keypoints.size());
  for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
    if (const auto p = depth->point_depth(f.keypoints[i].pt.x, f.keypoints[i].pt.y)) {
      pts[i] = *p;
      order.emplace_back(-f.keypoints[i].response, static_cast<int>(i));
    }
  }
  std::sort(order.begin(), order.end());
  kf->descriptors.create(static_cast<int>(order.size()), f.descriptors.cols, CV_32F);
  for (std::size_t r = 0; r < order.size(); ++r) {
    f.descriptors.row(order[r].second).copyTo(kf->descriptors.row(static_cast<int>(r)));
    kf->points.push_back(pts[static_cast<std::size_t>(order[r].second)]);
  }
  kf->score_descriptors =
      kf->descriptors.rowRange(0, std::min(kf->descriptors.rows, std::max(0, options_.score_keypoints)))
          .clone();
  const RgbdFrame& frame = *f.frame;
  cv::resize(frame.depth, kf->depth, cv::Size(), options_.depth_scale, options_.depth_scale,
             cv::INTER_NEAREST);
  kf->camera = frame.depth_camera.scaled(kf->depth.cols, kf->depth.rows);

  // Candidates: earlier keyframes at least min_gap_frames older, by appearance score.
  std::vector<std::pair<int, std::size_t>> scored;  // (-score, keyframe index)
  if (kf->descriptors.rows > 0) {
    const colour::DescriptorIndex index(kf->descriptors, match_options(options_));
    for (std::size_t k = 0; k < keyframes_.size(); ++k) {
      const Keyframe& ref = *keyframes_[k];
      if (ref.seq + static_cast<std::uint64_t>(std::max(0, options_.min_gap_frames)) > f.seq) continue;
      ++res.scored;
      const int score = static_cast<int>(ratio_matches(index, ref.score_descriptors, options_.ratio).size());
      if (score >= options_.min_score) scored.emplace_back(-score, k);
    }
    std::sort(scored.begin(), scored.end());
    if (scored.size() > static_cast<std::size_t>(std::max(0, options_.max_candidates)))
      scored.resize(static_cast<std::size_t>(std::max(0, options_.max_candidates)));
    if (scored.empty()) ++counts_.without_candidate;
    mapping::DepthPyramid cur_pyr;
    if (!scored.empty()) cur_pyr = mapping::build_pyramid(kf->depth, kf->camera, icp_);
    for (const auto& [neg_score, k] : scored) {
      LoopCandidate c = verify(*keyframes_[k], *kf, index, cur_pyr, &res);
      c.score = -neg_score;
      ++counts_.verified;
      if (!c.reason.empty()) ++counts_.refused[c.reason];
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "keyframe %llu vs %llu: score %d, %d matches, %d inliers, ICP %d (%.2f), rms %.1f mm, "
                    "%.1f mm / %.2f deg from RANSAC, support %d: %s",
                    static_cast<unsigned long long>(f.seq), static_cast<unsigned long long>(c.ref_seq),
                    c.score, c.matches, c.ransac_inliers, c.icp_inliers, c.icp_inlier_share,
                    c.icp_rms_m * 1e3, c.correction_m * 1e3, c.correction_deg, c.support,
                    c.refused.empty() ? "verified" : c.refused.c_str());
      counts_.events.emplace_back(buf);
      res.candidates.push_back(std::move(c));
    }
  } else {
    ++counts_.without_candidate;
  }
  if (res.found) {
    ++counts_.loops;
    char buf[200];
    std::snprintf(buf, sizeof buf, "loop %llu->%llu: %d ICP inliers, rms %.1f mm, %d RANSAC inliers",
                  static_cast<unsigned long long>(res.ref_seq), static_cast<unsigned long long>(res.cur_seq),
                  res.icp_inliers, res.icp_rms_m * 1e3, res.ransac_inliers);
    res.status = buf;
  } else {
    res.status = scored.empty() ? "no candidate" : "every candidate refused";
  }
  counts_.stored_bytes += kf->bytes();
  keyframes_.push_back(std::move(kf));
  res.cpu_ms = thread_cpu_ms() - t0;
  counts_.cpu_ms_total += res.cpu_ms;
  counts_.cpu_ms_max = std::max(counts_.cpu_ms_max, res.cpu_ms);
  return res;
}

LoopCandidate LoopDetector::verify(const Keyframe& ref, const Keyframe& cur,
                                   const colour::DescriptorIndex& cur_index,
                                   const mapping::DepthPyramid& cur_pyr, LoopResult* res) const {
  LoopCandidate c;
  c.ref_seq = ref.seq;
  const auto refuse = [&](const char* reason, const std::string& detail) {
    c.reason = reason;
    c.refused = std::string(reason) + ": " + detail;
    return c;
  };
  // Matches ref row -> cur row, as 3D pairs: a (cur frame) -> b (ref frame).
  const auto m = ratio_matches(cur_index, ref.descriptors, options_.ratio);
  c.matches = static_cast<int>(m.size());
  if (c.matches < std::max(3, options_.min_matches))
    return refuse("few matches", std::to_string(c.matches) + " < " + std::to_string(options_.min_matches));
  std::vector<Eigen::Vector3d> a, b;
  for (const auto& [r, k] : m) {
    a.push_back(cur.points[static_cast<std::size_t>(k)]);
    b.push_back(ref.points[static_cast<std::size_t>(r)]);
  }
  // Seeded 3-point RANSAC (the same samples on every run and any thread), Horn's closed
  // form (eq. 6) per sample and on the inliers (rigid/rigid_ransac.hpp).
  mapping::RigidRansacOptions ro;
  ro.inlier_m = options_.inlier_m;
  ro.iterations = options_.ransac_iterations;
  ro.seed = options_.seed ^ (ref.seq * 0x9E3779B97F4A7C15ull) ^ (cur.seq + 0x632BE59BD9B4E019ull);
  const mapping::RigidRansacResult ransac = mapping::rigid_ransac(a, b, ro);
  const Eigen::Isometry3d best = ransac.T;
  const std::vector<int>& in = ransac.inliers;
  c.ransac_inliers = static_cast<int>(in.size());
  c.T_ransac = best;
  const double share = static_cast<double>(in.size()) / static_cast<double>(a.size());
  if (c.ransac_inliers < options_.min_inliers)
    return refuse("few inliers",
                  std::to_string(c.ransac_inliers) + " < " + std::to_string(options_.min_inliers));
  if (share < options_.min_inlier_share) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.2f of %d matches < %.2f", share, c.matches, options_.min_inlier_share);
    return refuse("low inlier share", buf);
  }
  if (const double s = spread(b, in); s < options_.min_spread_m) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "inliers spread %.3f m < %.3f m", s, options_.min_spread_m);
    return refuse("inliers not spread", buf);
  }
  // ICP refinement of the RANSAC motion on the two depth images; it must agree.
  const mapping::DepthPyramid ref_pyr = mapping::build_pyramid(ref.depth, ref.camera, icp_);
  const mapping::IcpResult icp = mapping::align_projective(cur_pyr, ref_pyr, best, icp_);
  c.icp_inliers = icp.inliers;
  c.icp_inlier_share = icp.inlier_share;
  c.icp_rms_m = icp.rms_m;
  c.T_icp = icp.T_ref_cur;
  const Eigen::Isometry3d d = best.inverse() * icp.T_ref_cur;
  c.correction_m = d.translation().norm();
  c.correction_deg = angle_deg(d.linear());
  if (!icp.valid) return refuse("ICP failed", icp.status);
  char buf[96];
  if (icp.rms_m > options_.icp_max_rms_m) {
    std::snprintf(buf, sizeof buf, "rms %.1f mm > %.1f mm", icp.rms_m * 1e3, options_.icp_max_rms_m * 1e3);
    return refuse("ICP rms", buf);
  }
  if (c.correction_m > options_.max_correction_m || c.correction_deg > options_.max_correction_deg) {
    std::snprintf(buf, sizeof buf, "ICP moved %.1f mm / %.2f deg from RANSAC (> %.0f mm / %.1f deg)",
                  c.correction_m * 1e3, c.correction_deg, options_.max_correction_m * 1e3,
                  options_.max_correction_deg);
    return refuse("ICP disagrees", buf);
  }
  c.support = static_cast<int>(mapping::rigid_inliers(icp.T_ref_cur, a, b, options_.support_m).size());
  if (c.support < options_.min_inliers) {
    std::snprintf(buf, sizeof buf, "%d matches within %.0f mm of the ICP motion < %d", c.support,
                  options_.support_m * 1e3, options_.min_inliers);
    return refuse("ICP unsupported", buf);
  }
  // Verified: the one with the most ICP inliers becomes the closure.
  if (!res->found || icp.inliers > res->icp_inliers) {
    res->found = true;
    res->ref_seq = ref.seq;
    res->T_ref_cur = icp.T_ref_cur;
    res->information = icp.information;
    res->icp_inliers = icp.inliers;
    res->icp_rms_m = icp.rms_m;
    res->ransac_inliers = c.ransac_inliers;
  }
  return c;
}

Report loop_report(const LoopCounts& c) {
  Report r;
  r.name = "loop_closure";
  nlohmann::json j;
  j["keyframes"] = c.keyframes;
  j["keyframes_without_depth"] = c.keyframes_without_depth;
  j["without_candidate"] = c.without_candidate;
  j["verified"] = c.verified;
  j["loops"] = c.loops;
  j["refused"] = c.refused;
  int refused = 0;
  for (const auto& [why, n] : c.refused) refused += n;
  j["refused_total"] = refused;
  j["cpu_ms_per_keyframe"] = c.keyframes > 0 ? c.cpu_ms_total / c.keyframes : 0.0;
  j["cpu_ms_max"] = c.cpu_ms_max;
  j["stored_bytes"] = c.stored_bytes;
  j["candidates"] = c.events;
  j["summary"] = c.summary();
  r.json = j.dump(2) + "\n";
  r.markdown = "# Loop closure\n\n" + c.summary() + "\n";
  if (!c.events.empty()) r.markdown += "\nCandidates verified:\n\n";
  for (const auto& e : c.events) r.markdown += "- " + e + "\n";
  return r;
}

}  // namespace rgbdflow::loop
