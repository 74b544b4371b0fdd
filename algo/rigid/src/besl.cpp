// Besl-McKay registration with iterative threshold rejection, eqs. 6-7.
#include "rgbdflow/rigid/besl.hpp"

#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include <Eigen/SVD>

namespace rgbdflow::mapping {

Eigen::Isometry3d rigid_svd(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                            const std::vector<int>& indices) {
  std::vector<int> idx = indices;
  if (idx.empty()) {
    idx.resize(a.size());
    std::iota(idx.begin(), idx.end(), 0);
  }
  if (idx.size() < 3) throw std::invalid_argument("rigid_svd: need at least 3 points");
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (int i : idx) {
    ca += a[static_cast<std::size_t>(i)];
    cb += b[static_cast<std::size_t>(i)];
  }
  ca /= static_cast<double>(idx.size());
  cb /= static_cast<double>(idx.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int i : idx)
    h += (a[static_cast<std::size_t>(i)] - ca) * (b[static_cast<std::size_t>(i)] - cb).transpose();
  // Eq. 6 in closed form: R = V diag(1, 1, det(V U^T)) U^T (Arun / Horn / Besl-McKay).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  t.translation() = cb - t.linear() * ca;
  return t;
}

Eigen::Matrix3d point_scatter(const std::vector<Eigen::Vector3d>& p, const std::vector<int>& idx) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += p[static_cast<std::size_t>(i)];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx)
    cov += (p[static_cast<std::size_t>(i)] - c) * (p[static_cast<std::size_t>(i)] - c).transpose();
  return cov / static_cast<double>(idx.size());
}

namespace {

double collinearity(const std::vector<Eigen::Vector3d>& p, const std::vector<int>& idx) {
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(point_scatter(p, idx)).singularValues();
  if (!(sv[0] > 0)) return 0.0;
  return std::sqrt(sv[1] / sv[0]);  // ratio of the spreads along the two main axes
}

bool ransac_start(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                  const BeslOptions& o, Eigen::Isometry3d& best) {
  const int n = static_cast<int>(a.size());
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  const double thr2 = o.ransac_threshold_m * o.ransac_threshold_m;
  int best_count = -1;
  double best_cost = 0;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    const std::vector<int> s = {i, j, k};
    if (collinearity(a, s) < 1e-3) continue;
    const Eigen::Isometry3d t = rigid_svd(a, b, s);
    int count = 0;
    double cost = 0;
    for (int m = 0; m < n; ++m) {
      const double e2 = (t * a[static_cast<std::size_t>(m)] - b[static_cast<std::size_t>(m)]).squaredNorm();
      if (e2 < thr2) {
        ++count;
        cost += e2;
      }
    }
    if (count > best_count || (count == best_count && cost < best_cost)) {
      best_count = count;
      best_cost = cost;
      best = t;
    }
  }
  if (best_count < 3) return false;
  // Refit on the consensus set so the start is least-squares, not a 3-point guess.
  std::vector<int> in;
  for (int m = 0; m < n; ++m)
    if ((best * a[static_cast<std::size_t>(m)] - b[static_cast<std::size_t>(m)]).squaredNorm() < thr2)
      in.push_back(m);
  if (in.size() >= 3 && collinearity(a, in) >= o.collinear_tolerance) best = rigid_svd(a, b, in);
  return true;
}

}  // namespace

BeslResult register_points(const std::vector<Eigen::Vector3d>& sfm, const std::vector<Eigen::Vector3d>& depth,
                           const Eigen::Vector3d& scale_xyz, const BeslOptions& o) {
  if (sfm.size() != depth.size())
    throw std::invalid_argument("register_points: sfm and depth differ in size");
  if (o.thresholds_m.empty()) throw std::invalid_argument("register_points: no thresholds");
  BeslResult r;
  const int n = static_cast<int>(sfm.size());
  if (n < 3) {
    r.status = "need at least 3 tie points, got " + std::to_string(n);
    return r;
  }
  std::vector<Eigen::Vector3d> a(sfm.size());
  for (std::size_t i = 0; i < sfm.size(); ++i) a[i] = sfm[i].cwiseProduct(scale_xyz);  // eq. 5

  std::vector<int> current(static_cast<std::size_t>(n));
  std::iota(current.begin(), current.end(), 0);
  if (collinearity(a, current) < o.collinear_tolerance) {
    r.status = "the " + std::to_string(n) + " SFM points are collinear (or coincide): rotation undetermined";
    return r;
  }

  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  bool have_start = false;
  if (o.ransac) {
    have_start = ransac_start(a, depth, o, t);
    if (!have_start) {
      r.status = "RANSAC found no 3 pairs agreeing within " + std::to_string(o.ransac_threshold_m) + " m";
      return r;
    }
  }
  // The first residuals come from the RANSAC start (if any) so that gross outliers
  // cannot drag the first least-squares solution; afterwards each iteration solves eq. 6
  // on the survivors and drops the pairs beyond the threshold (eq. 7).
  std::vector<int> keep;
  int iteration = 0;
  for (double thr : o.thresholds_m) {
    for (int it = 0; it < o.max_iterations_per_threshold; ++it) {
      if (!have_start) t = rigid_svd(a, depth, current);
      have_start = false;
      BeslIteration rec;
      rec.threshold_m = thr;
      rec.iteration = ++iteration;
      rec.check_points = static_cast<int>(current.size());
      keep.clear();
      for (int i : current) {
        const Eigen::Vector3d e = t * a[static_cast<std::size_t>(i)] - depth[static_cast<std::size_t>(i)];
        rec.mean_abs_error_m += e.cwiseAbs();
        if (e.norm() <= thr) keep.push_back(i);
      }
      rec.mean_abs_error_m /= static_cast<double>(current.size());
      rec.rejected = static_cast<int>(current.size() - keep.size());
      r.iterations.push_back(rec);
      if (keep.size() < 3) {
        r.status = "all pairs rejected: only " + std::to_string(keep.size()) + " of " + std::to_string(n) +
                   " within " + std::to_string(thr) + " m (no consistent rigid transform)";
        return r;
      }
      if (collinearity(a, keep) < o.collinear_tolerance) {
        r.status = "the " + std::to_string(keep.size()) + " pairs left at " + std::to_string(thr) +
                   " m are collinear: rotation undetermined";
        return r;
      }
      const bool done = keep.size() == current.size();
      current.swap(keep);
      if (done) break;
    }
  }
  // Final solve on the survivors and its error (the last Table-2 row's figures).
  t = rigid_svd(a, depth, current);
  double ss = 0;
  for (int i : current) {
    const Eigen::Vector3d e = t * a[static_cast<std::size_t>(i)] - depth[static_cast<std::size_t>(i)];
    r.final_mean_abs_error_m += e.cwiseAbs();
    ss += e.squaredNorm();
  }
  r.final_mean_abs_error_m /= static_cast<double>(current.size());
  r.final_rms_m = std::sqrt(ss / static_cast<double>(current.size()));
  r.T_depth_sfm = t;
  r.inliers = current;
  r.valid = true;
  r.status = "ok";
  return r;
}

}  // namespace rgbdflow::mapping
