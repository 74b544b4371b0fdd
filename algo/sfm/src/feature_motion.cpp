// Metric frame-to-keyframe motion from matched keypoints with depth (feature_motion.hpp).
#include "rgbdflow/sfm/feature_motion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "rgbdflow/rigid/besl.hpp"
#include "rgbdflow/rigid/rigid_ransac.hpp"

namespace rgbdflow::colour {

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string FeatureMotionCounts::summary() const {
  std::string s = "feature motion: " + std::to_string(accepted) + " of " + std::to_string(pairs) +
                  " frames placed against their keyframe; refused:";
  if (refused.empty()) s += " none";
  bool first = true;
  for (const auto& [why, n] : refused) {
    s += (first ? " " : ", ") + why + " " + std::to_string(n);
    first = false;
  }
  if (!gt_translation_error_m.empty()) {
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "; against the ground truth (%zu): translation error median %.1f mm, 90 %% %.1f mm, max %.1f mm; "
        "rotation median %.3f deg, max %.3f deg",
        gt_translation_error_m.size(), quantile(gt_translation_error_m, 0.5) * 1e3,
        quantile(gt_translation_error_m, 0.9) * 1e3, quantile(gt_translation_error_m, 1.0) * 1e3,
        quantile(gt_rotation_error_deg, 0.5), quantile(gt_rotation_error_deg, 1.0));
    s += buf;
  }
  return s;
}

FeatureMotionEstimator::FeatureMotionEstimator(const FeatureMotionOptions& options) : options_(options) {}

FeatureMotion FeatureMotionEstimator::refuse(FeatureMotion r, const char* reason, const std::string& detail) {
  r.valid = false;
  r.reason = reason;
  r.status = std::string(reason) + ": " + detail;
  ++counts_.refused[reason];
  return r;
}

FeatureMotion FeatureMotionEstimator::estimate(const Matches& m) {
  FeatureMotion r;
  r.ref_seq = m.ref_seq;
  r.cur_seq = m.cur_seq;
  r.matches = static_cast<int>(m.matches.size());
  if (!m.valid || !m.ref || !m.cur) {
    r.status = m.status.empty() ? "no reference keyframe" : m.status;
    return r;  // nothing to estimate (the first frame, a frame not detected): not a refusal
  }
  ++counts_.pairs;
  if (!m.ref->frame || !m.cur->frame) return refuse(r, "no frames", "the features carry no source frame");
  if (m.ref->seq != ref_seq_ || !ref_depth_) {
    ref_depth_ = colour_depth(m.ref->frame.get(), depth_options());
    ref_seq_ = m.ref->seq;
  }
  const auto cur_depth = colour_depth(m.cur->frame.get(), depth_options());
  if (!ref_depth_ || !cur_depth) return refuse(r, "no depth", "a frame of the pair has no depth image");
  std::vector<Eigen::Vector3d> a, b;  // cur, ref (depth camera frames)
  a.reserve(m.matches.size());
  b.reserve(m.matches.size());
  for (const Match& mt : m.matches) {
    const cv::Point2f& pr = m.ref->keypoints[static_cast<std::size_t>(mt.ref)].pt;
    const cv::Point2f& pc = m.cur->keypoints[static_cast<std::size_t>(mt.cur)].pt;
    const auto xr = ref_depth_->point_depth(pr.x, pr.y);
    if (!xr) continue;
    const auto xc = cur_depth->point_depth(pc.x, pc.y);
    if (!xc) continue;
    b.push_back(*xr);
    a.push_back(*xc);
  }
  r.with_depth = static_cast<int>(a.size());
  char buf[160];
  if (r.with_depth < std::max(3, options_.min_inliers)) {
    std::snprintf(buf, sizeof buf, "%d matches with depth at both ends < %d", r.with_depth,
                  options_.min_inliers);
    return refuse(r, "few matches with depth", buf);
  }
  mapping::RigidRansacOptions ro;
  ro.inlier_m = options_.inlier_m;
  ro.iterations = options_.ransac_iterations;
  ro.seed = options_.seed ^ (m.ref_seq * 0x9E3779B97F4A7C15ull) ^ (m.cur_seq + 0x632BE59BD9B4E019ull);
  const mapping::RigidRansacResult ransac = mapping::rigid_ransac(a, b, ro);
  r.inliers = static_cast<int>(ransac.inliers.size());
  if (r.inliers < options_.min_inliers) {
    std::snprintf(buf, sizeof buf, "%d < %d", r.inliers, options_.min_inliers);
    return refuse(r, "few inliers", buf);
  }
  const double share = static_cast<double>(r.inliers) / r.with_depth;
  if (share < options_.min_inlier_share) {
    std::snprintf(buf, sizeof buf, "%.2f of %d < %.2f", share, r.with_depth, options_.min_inlier_share);
    return refuse(r, "low inlier share", buf);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(mapping::point_scatter(b, ransac.inliers),
                                                          Eigen::EigenvaluesOnly);
  if (const double s = std::sqrt(std::max(0.0, es.eigenvalues()[1])); s < options_.min_spread_m) {
    std::snprintf(buf, sizeof buf, "inliers spread %.3f m < %.3f m", s, options_.min_spread_m);
    return refuse(r, "inliers not spread", buf);
  }
  r.T_ref_cur = ransac.T;
  double sq = 0;
  for (const int i : ransac.inliers) {
    const Eigen::Vector3d p = ransac.T * a[static_cast<std::size_t>(i)];
    sq += (p - b[static_cast<std::size_t>(i)]).squaredNorm();
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() << 0, p.z(), -p.y(), -p.z(), 0, p.x(), p.y(), -p.x(), 0;  // -[p]x
    J.rightCols<3>().setIdentity();
    r.information += J.transpose() * J;
  }
  r.rms_m = std::sqrt(sq / r.inliers);
  r.valid = true;
  r.status = "ok";
  ++counts_.accepted;
  const auto& ga = m.ref->frame->T_world_camera_gt;
  const auto& gb = m.cur->frame->T_world_camera_gt;
  if (ga && gb) {
    const Eigen::Isometry3d d = (ga->inverse() * *gb).inverse() * r.T_ref_cur;
    counts_.gt_translation_error_m.push_back(d.translation().norm());
    counts_.gt_rotation_error_deg.push_back(Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI);
  }
  return r;
}

}  // namespace rgbdflow::colour
