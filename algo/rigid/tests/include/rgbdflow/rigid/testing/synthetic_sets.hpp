// Synthetic corresponding point sets with a known similarity and injected outliers,
// shared by the Pauta and Besl tests.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::mapping::test {

struct PointSets {
  std::vector<Eigen::Vector3d> sfm, depth;
  std::vector<bool> outlier;
  double scale = 1;
  Eigen::Isometry3d T_depth_sfm = Eigen::Isometry3d::Identity();
};

/// depth = T * (scale * sfm) for inliers; outliers get their depth point moved by
/// 0.3-1.5 m in a random direction. `noise_m`: Gaussian noise on every depth point.
inline PointSets make_sets(int n, double outlier_share, double scale, const Eigen::Isometry3d& T,
                           unsigned seed, double noise_m = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-2.0, 2.0), uy(-1.2, 1.2), uz(0.5, 3.0), um(0.3, 1.5);
  std::normal_distribution<double> g(0.0, 1.0);
  PointSets s;
  s.scale = scale;
  s.T_depth_sfm = T;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d(ux(rng), uy(rng), uz(rng));
    s.sfm.push_back(T.inverse() * d / scale);
    Eigen::Vector3d dn = d + noise_m * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const bool out = i < static_cast<int>(outlier_share * n);
    if (out) dn += um(rng) * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    s.depth.push_back(dn);
    s.outlier.push_back(out);
  }
  // Interleave outliers with inliers so nothing depends on the order.
  std::vector<std::size_t> perm(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  PointSets p = s;
  for (std::size_t i = 0; i < perm.size(); ++i) {
    p.sfm[i] = s.sfm[perm[i]];
    p.depth[i] = s.depth[perm[i]];
    p.outlier[i] = s.outlier[perm[i]];
  }
  return p;
}

inline Eigen::Isometry3d some_transform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.8, 0.5).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.25, -0.4, 2.1);
  return T;
}

}  // namespace rgbdflow::mapping::test
