// Seeded 3-point RANSAC for a rigid motion between paired points (rigid_ransac.hpp).
#include "rgbdflow/rigid/rigid_ransac.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "rgbdflow/rigid/besl.hpp"

namespace rgbdflow::mapping {

std::vector<int> rigid_inliers(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& a,
                               const std::vector<Eigen::Vector3d>& b, double thr, double* cost) {
  std::vector<int> in;
  double c = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    const double e2 = (T * a[i] - b[i]).squaredNorm();
    if (e2 < thr * thr) {
      in.push_back(static_cast<int>(i));
      c += e2;
    }
  }
  if (cost) *cost = c;
  return in;
}

RigidRansacResult rigid_ransac(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                               const RigidRansacOptions& o) {
  RigidRansacResult res;
  const std::size_t n = std::min(a.size(), b.size());
  if (n < 3) return res;
  std::mt19937_64 rng(o.seed);
  const double thr = o.inlier_m;
  std::size_t best_count = 0;
  double best_cost = 0;
  const auto at = [](const std::vector<Eigen::Vector3d>& p, int i) -> const Eigen::Vector3d& {
    return p[static_cast<std::size_t>(i)];
  };
  for (int it = 0; it < o.iterations; ++it) {
    const int i = static_cast<int>(rng() % n), j = static_cast<int>(rng() % n),
              k = static_cast<int>(rng() % n);
    if (i == j || j == k || i == k) continue;
    const auto rigid_pair = [&](int p, int q) {
      return std::abs((at(a, p) - at(a, q)).norm() - (at(b, p) - at(b, q)).norm()) < 2 * thr;
    };
    if (!rigid_pair(i, j) || !rigid_pair(j, k) || !rigid_pair(i, k)) continue;
    // A triangle lower than 2 thr over its longest side leaves the rotation about that
    // side to the noise.
    const Eigen::Vector3d e1 = at(b, j) - at(b, i), e2 = at(b, k) - at(b, i);
    const double longest = std::max({e1.norm(), e2.norm(), (e2 - e1).norm()});
    if (!(e1.cross(e2).norm() >= 2 * thr * longest)) continue;
    const Eigen::Isometry3d T = rigid_svd(a, b, {i, j, k});
    double cost = 0;
    const std::size_t count = rigid_inliers(T, a, b, thr, &cost).size();
    if (count > best_count || (count == best_count && count > 0 && cost < best_cost)) {
      res.T = T;
      res.found = true;
      best_count = count;
      best_cost = cost;
    }
  }
  res.inliers = rigid_inliers(res.T, a, b, thr);
  for (int refit = 0; refit < o.refits && res.inliers.size() >= 3; ++refit) {
    res.T = rigid_svd(a, b, res.inliers);
    res.inliers = rigid_inliers(res.T, a, b, thr);
  }
  return res;
}

}  // namespace rgbdflow::mapping
