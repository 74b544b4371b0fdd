// Rigid transform between scaled SFM points and depth points: Besl-McKay / Horn
// closed form by SVD (eq. 6) with iterative rejection of pairs whose distance after
// the transform (eq. 7) exceeds a threshold; optional RANSAC start (section 3.4.3).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::mapping {

struct BeslOptions {
  /// Rejection thresholds [m], applied in order; each stage iterates until no pair
  /// exceeds it (eq. 7). A decreasing list reproduces the paper's Table 2 layout.
  std::vector<double> thresholds_m = {0.2, 0.1, 0.05};
  int max_iterations_per_threshold = 50;
  bool ransac = true;  ///< initial transform from a 3-point RANSAC
  int ransac_iterations = 500;
  double ransac_threshold_m = 0.05;  ///< consensus distance of the RANSAC start [m]
  std::uint64_t seed = 1;
  double collinear_tolerance =
      1e-6;  ///< failure when sigma_2 / sigma_1 of the centred SFM points is below this
};

struct BeslIteration {
  double threshold_m = 0;
  int iteration = 0;                                           ///< running number over all stages, from 1
  int check_points = 0;                                        ///< pairs used in this iteration's solve
  Eigen::Vector3d mean_abs_error_m = Eigen::Vector3d::Zero();  ///< mean |residual| in X, Y, Z
  int rejected = 0;                                            ///< pairs above threshold after this solve
};

struct BeslResult {
  bool valid = false;
  std::string status;
  Eigen::Isometry3d T_depth_sfm = Eigen::Isometry3d::Identity();  ///< depth ≈ T * (scale * sfm)
  std::vector<BeslIteration> iterations;
  std::vector<int> inliers;  ///< indices of the pairs kept at the end
  Eigen::Vector3d final_mean_abs_error_m = Eigen::Vector3d::Zero();
  double final_rms_m = 0;
};

/// Least-squares rigid transform (eq. 6): argmin_{R,t} sum |R a_i + t - b_i|^2 over
/// the selected indices (all when empty). Throws on fewer than 3 indices.
Eigen::Isometry3d rigid_svd(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                            const std::vector<int>& indices = {});

/// Scatter of the selected points about their centroid: (1/n) sum (p_i - c)(p_i - c)^T
/// [m^2]; its eigenvalues are the squared spreads along the principal axes.
Eigen::Matrix3d point_scatter(const std::vector<Eigen::Vector3d>& p, const std::vector<int>& indices);

/// Scales `sfm` by `scale_xyz` (eq. 5; isotropic when all equal), then registers it to
/// `depth` with iterative threshold rejection.
BeslResult register_points(const std::vector<Eigen::Vector3d>& sfm, const std::vector<Eigen::Vector3d>& depth,
                           const Eigen::Vector3d& scale_xyz, const BeslOptions& options = {});

}  // namespace rgbdflow::mapping
