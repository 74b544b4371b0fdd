// Least-squares plane fitting from incremental first and second moments (the
// "integral" statistics of Feng, Taguchi & Kamat, ICRA 2014), and the winner-take-all
// flatness of a plane. Plain Eigen; shared by planes, plane_odometry and wta_scorer.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rgbdflow::planes {

/// Sums of p and p p^T about a fixed reference point (reduces cancellation when
/// the points are far from the origin). Merging two sets is adding their sums.
struct Moments {
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();  ///< reference point all sums are taken about
  double n = 0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;

  void add(double x, double y, double z) {
    x -= ref.x(), y -= ref.y(), z -= ref.z();
    n += 1;
    s += Eigen::Vector3d(x, y, z);
    sxx += x * x, sxy += x * y, sxz += x * z, syy += y * y, syz += y * z, szz += z * z;
  }
  /// Adds another set's sums (re-referenced when its reference point differs).
  void merge(const Moments& o);
  [[nodiscard]] Eigen::Vector3d mean() const { return ref + s / n; }
};

struct PlaneFitResult {
  bool ok = false;                                     ///< false: fewer than 3 points
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit; towards the origin (camera)
  double d = 0;                                        ///< n . p + d = 0 [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< [m]
  double mse_m2 = 0;     ///< mean squared point-to-plane distance = smallest covariance eigenvalue [m^2]
  double curvature = 0;  ///< lambda_min / (sum of eigenvalues); 0 for a perfect plane
  double second_m2 = 0;  ///< middle eigenvalue [m^2]: ~0 for collinear points
};

/// Total least squares plane of the moments (eigenvector of the smallest covariance eigenvalue).
PlaneFitResult fit_plane(const Moments& m);
/// Only the fit MSE (smallest covariance eigenvalue, closed form; ~20x cheaper than
/// fit_plane). Returns +inf for fewer than 3 points.
double fit_mse(const Moments& m);
/// Convenience: fit to points.
PlaneFitResult fit_plane(const std::vector<Eigen::Vector3d>& points);

/// RMS point-to-plane distance [m].
double plane_rms(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& normal, double d);

/// Winner-take-all flatness: plane area / depth error [m^2 / m]. An error below
/// `min_error_m` counts as that (a noise-free plane is not infinitely flat).
inline double flatness(double area_m2, double rms_m, double min_error_m = 1e-4) {
  return area_m2 / (rms_m > min_error_m ? rms_m : min_error_m);
}

}  // namespace rgbdflow::planes
