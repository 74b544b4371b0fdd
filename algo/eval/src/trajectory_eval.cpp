// ATE and RPE after the TUM RGB-D benchmark scripts (see trajectory_eval.hpp).
#include "rgbdflow/eval/trajectory_eval.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/SVD>

namespace rgbdflow::eval {

const char* alignment_name(Alignment a) {
  switch (a) {
    case Alignment::kNone:
      return "none";
    case Alignment::kRigid:
      return "rigid";
    case Alignment::kSimilarity:
      return "sim";
  }
  return "?";
}

const char* delta_unit_name(DeltaUnit u) { return u == DeltaUnit::kFrames ? "frames" : "s"; }

ErrorStats error_stats(const std::vector<double>& e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double v : e) {
    sum += v;
    sum2 += v * v;
  }
  const double n = static_cast<double>(e.size());
  s.rmse = std::sqrt(sum2 / n);
  s.mean = sum / n;
  double var = 0;
  for (double v : e) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size() / 2;
  s.median = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  s.min = sorted.front();
  s.max = sorted.back();
  return s;
}

PointAlignment align_points(const std::vector<Eigen::Vector3d>& model,
                            const std::vector<Eigen::Vector3d>& data, bool with_scale) {
  PointAlignment a;
  const std::size_t n = std::min(model.size(), data.size());
  if (n == 0) return a;
  Eigen::Vector3d mu_m = Eigen::Vector3d::Zero(), mu_d = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mu_m += model[i];
    mu_d += data[i];
  }
  mu_m /= static_cast<double>(n);
  mu_d /= static_cast<double>(n);
  // Cross-covariance Σ (data_c · model_c^T); evaluate_ate.py takes svd(W^T) of the same matrix.
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d mc = model[i] - mu_m;
    sigma += (data[i] - mu_d) * mc.transpose();
    var_m += mc.squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;  // no reflection
  a.R = svd.matrixU() * S * svd.matrixV().transpose();
  if (with_scale && var_m > 0)
    a.scale = (svd.singularValues().asDiagonal() * S).trace() / var_m;  // Umeyama eq. 42
  a.t = mu_d - a.scale * a.R * mu_m;
  return a;
}

std::vector<TimedPose> as_dict(const std::vector<TimedPose>& poses) {
  std::map<double, TimedPose> m;
  for (const auto& p : poses) m[p.stamp_s] = p;
  std::vector<TimedPose> out;
  out.reserve(m.size());
  for (auto& kv : m) out.push_back(kv.second);
  return out;
}

AteResult evaluate_ate(const std::vector<TimedPose>& gt_in, const std::vector<TimedPose>& est_in,
                       const AteOptions& options) {
  AteResult r;
  r.alignment = options.alignment;
  const auto gt = as_dict(gt_in);
  const auto est = as_dict(est_in);
  std::vector<double> tg, te;
  for (const auto& p : gt) tg.push_back(p.stamp_s);
  for (const auto& p : est) te.push_back(p.stamp_s);
  const auto matches = io::associate(tg, te, options.offset_s, options.max_difference_s);
  if (matches.size() < (options.alignment == Alignment::kNone ? 1u : 3u)) {
    r.error = "only " + std::to_string(matches.size()) + " timestamp pairs within " +
              std::to_string(options.max_difference_s) + " s (gt: " + std::to_string(gt.size()) +
              " poses, estimate: " + std::to_string(est.size()) + "); need at least " +
              (options.alignment == Alignment::kNone ? "1" : "3");
    return r;
  }
  std::vector<Eigen::Vector3d> model, data;
  for (const auto& [i, j] : matches) {
    data.push_back(gt[i].T_world_camera.translation());
    model.push_back(est[j].T_world_camera.translation());
    r.gt_stamps_s.push_back(tg[i]);
    r.est_stamps_s.push_back(te[j]);
  }
  if (options.alignment != Alignment::kNone)
    r.T_gt_est = align_points(model, data, options.alignment == Alignment::kSimilarity);
  for (std::size_t k = 0; k < model.size(); ++k) {
    const Eigen::Vector3d aligned = r.T_gt_est.scale * r.T_gt_est.R * model[k] + r.T_gt_est.t;
    r.est_xyz_aligned.push_back(aligned);
    r.gt_xyz.push_back(data[k]);
    r.errors_m.push_back((aligned - data[k]).norm());
  }
  r.stats = error_stats(r.errors_m);
  r.ok = true;
  return r;
}

std::size_t find_closest_index(const std::vector<double>& L, double t) {
  std::size_t beginning = 0, end = L.size(), best = 0;
  if (L.empty()) return 0;
  double difference = std::abs(L[0] - t);
  while (beginning < end) {
    const std::size_t middle = (end + beginning) / 2;
    if (std::abs(L[middle] - t) < difference) {
      difference = std::abs(L[middle] - t);
      best = middle;
    }
    if (t == L[middle]) return middle;
    if (L[middle] > t)
      end = middle;
    else
      beginning = middle + 1;
  }
  return best;
}

namespace {

double compute_angle(const Eigen::Isometry3d& T) {
  return std::acos(std::min(1.0, std::max(-1.0, (T.linear().trace() - 1.0) / 2.0)));
}

}  // namespace

RpeResult evaluate_rpe(const std::vector<TimedPose>& gt_in, const std::vector<TimedPose>& est_in,
                       const RpeOptions& options) {
  RpeResult r;
  r.options = options;
  const auto gt = as_dict(gt_in);
  const auto est = as_dict(est_in);
  if (gt.size() < 2 || est.size() < 2) {
    r.error = "need at least 2 poses in each trajectory (gt: " + std::to_string(gt.size()) +
              ", estimate: " + std::to_string(est.size()) + ")";
    return r;
  }
  std::vector<double> stamps_gt, stamps_est;
  for (const auto& p : gt) stamps_gt.push_back(p.stamp_s);
  for (const auto& p : est) stamps_est.push_back(p.stamp_s);

  // Overlap check of the script: distinct estimates that are mutual nearest neighbours.
  std::vector<double> est_return;
  for (double t_est : stamps_est) {
    const double t_gt = stamps_gt[find_closest_index(stamps_gt, t_est + options.offset_s)];
    const double t_back = stamps_est[find_closest_index(stamps_est, t_gt - options.offset_s)];
    if (std::find(est_return.begin(), est_return.end(), t_back) == est_return.end())
      est_return.push_back(t_back);
  }
  if (est_return.size() < 2) {
    r.error = "the timestamps of ground truth and estimate hardly overlap";
    return r;
  }

  const std::size_t n = est.size();
  std::vector<double> index_est(n);
  for (std::size_t i = 0; i < n; ++i)
    index_est[i] = options.unit == DeltaUnit::kFrames ? static_cast<double>(i) : stamps_est[i];
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = find_closest_index(index_est, index_est[i] + options.delta);
    if (j != n - 1) pairs.emplace_back(i, j);
  }

  std::vector<double> gt_dt;
  for (std::size_t k = 1; k < stamps_gt.size(); ++k) gt_dt.push_back(stamps_gt[k] - stamps_gt[k - 1]);
  const double gt_max_time_difference = 2 * error_stats(gt_dt).median;

  for (const auto& [i, j] : pairs) {
    const double se0 = stamps_est[i], se1 = stamps_est[j];
    const std::size_t g0 = find_closest_index(stamps_gt, se0 + options.offset_s);
    const std::size_t g1 = find_closest_index(stamps_gt, se1 + options.offset_s);
    if (std::abs(stamps_gt[g0] - (se0 + options.offset_s)) > gt_max_time_difference ||
        std::abs(stamps_gt[g1] - (se1 + options.offset_s)) > gt_max_time_difference)
      continue;
    Eigen::Isometry3d d_est = est[j].T_world_camera.inverse() * est[i].T_world_camera;
    d_est.translation() *= options.scale;
    const Eigen::Isometry3d d_gt = gt[g1].T_world_camera.inverse() * gt[g0].T_world_camera;
    const Eigen::Isometry3d error44 = d_est.inverse() * d_gt;
    r.trans_errors_m.push_back(error44.translation().norm());
    r.rot_errors_rad.push_back(compute_angle(error44));
    r.stamps.push_back({se0, se1, stamps_gt[g0], stamps_gt[g1]});
  }
  if (r.trans_errors_m.size() < 2) {
    r.error = "fewer than 2 pose pairs " + std::to_string(options.delta) + " " +
              delta_unit_name(options.unit) + " apart with matching ground truth (" + std::to_string(n) +
              " estimated poses)";
    return r;
  }
  r.trans_m = error_stats(r.trans_errors_m);
  std::vector<double> deg;
  for (double v : r.rot_errors_rad) deg.push_back(v * 180.0 / M_PI);
  r.rot_deg = error_stats(deg);
  r.ok = true;
  return r;
}

}  // namespace rgbdflow::eval
