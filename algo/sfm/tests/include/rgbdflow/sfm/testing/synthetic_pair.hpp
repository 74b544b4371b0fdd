// Synthetic tie points for the colour-motion tests and benchmark: random 3-D points
// seen by two pinhole cameras with a known relative pose, pixel noise and outliers.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace rgbdflow::colour::testing {

struct SyntheticPair {
  Eigen::Matrix3d K;
  Eigen::Isometry3d T_cur_ref;              ///< truth, metric
  std::vector<Eigen::Vector3d> X_ref;       ///< truth, metric, ref camera frame
  std::vector<cv::Point2d> ref_px, cur_px;  ///< observed (noisy; outliers replaced)
  std::vector<bool> outlier;
};

inline Eigen::Matrix3d test_K() {
  Eigen::Matrix3d K;
  K << 525, 0, 319.5, 0, 525, 239.5, 0, 0, 1;
  return K;
}

/// `n` points at depth [z_min, z_max] inside the ref image that stay inside the cur image.
inline SyntheticPair make_pair(const Eigen::Isometry3d& T_cur_ref, int n, double noise_px,
                               double outlier_share, unsigned seed, double z_min = 1.0, double z_max = 5.0) {
  SyntheticPair p;
  p.K = test_K();
  p.T_cur_ref = T_cur_ref;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uu(0, 639), vv(0, 479), zz(z_min, z_max), unit(0, 1);
  std::normal_distribution<double> noise(0, noise_px);
  const Eigen::Matrix3d Kinv = p.K.inverse();
  int guard = 0;
  while (static_cast<int>(p.X_ref.size()) < n && guard++ < 100 * n) {
    const Eigen::Vector3d X = Kinv * Eigen::Vector3d(uu(rng), vv(rng), 1.0) * zz(rng);
    const Eigen::Vector3d Y = T_cur_ref * X;
    if (Y.z() <= 0.1) continue;
    const Eigen::Vector3d a = p.K * X, b = p.K * Y;
    const cv::Point2d pa(a.x() / a.z(), a.y() / a.z()), pb(b.x() / b.z(), b.y() / b.z());
    if (pb.x < 0 || pb.y < 0 || pb.x > 639 || pb.y > 479) continue;
    p.X_ref.push_back(X);
    p.ref_px.push_back(pa + cv::Point2d(noise(rng), noise(rng)));
    p.cur_px.push_back(pb + cv::Point2d(noise(rng), noise(rng)));
    p.outlier.push_back(false);
  }
  for (std::size_t i = 0; i < p.cur_px.size(); ++i) {
    if (unit(rng) < outlier_share) {
      p.cur_px[i] = cv::Point2d(uu(rng), vv(rng));
      p.outlier[i] = true;
    }
  }
  return p;
}

inline Eigen::Isometry3d make_motion(double yaw_deg, double pitch_deg, double roll_deg,
                                     const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(roll_deg * M_PI / 180, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

inline double rotation_error_deg(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / M_PI;
}

inline double direction_error_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (a.norm() == 0 || b.norm() == 0) return 180.0;
  const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace rgbdflow::colour::testing
