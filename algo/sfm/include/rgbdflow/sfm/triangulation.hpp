// Space intersection of tie points for a keyframe pair with known relative pose (linear
// DLT, Hartley-Zisserman 12.2, then Gauss-Newton on the reprojection error in both views:
// the maximum-likelihood point for Gaussian pixel noise, H-Z 12.1), multi-view
// intersection of a track seen by several keyframes (same cost over all its views), plus
// the relative scale between two pairs that share a keyframe (from the depths of common
// tracks), used to chain pairs into one SFM frame.
#pragma once

#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace rgbdflow::colour {

struct TriangulationOptions {
  double max_reprojection_px = 2.0;  ///< reject points reprojecting farther in either view [px]
  double min_angle_deg = 0.25;       ///< reject points whose rays meet at a smaller angle [deg]
  int refine_iterations = 5;         ///< Gauss-Newton steps on the reprojection error (0: DLT only)
};

struct TriangulatedPoint {
  int input = -1;              ///< index into the correspondences given
  Eigen::Vector3d X_ref;       ///< in the ref camera frame, units of the given baseline
  double reprojection_px = 0;  ///< max over both views
  double angle_deg = 0;        ///< ray intersection angle
};

struct TriangulationResult {
  std::vector<TriangulatedPoint> points;
  int rejected_cheirality = 0;
  int rejected_reprojection = 0;
  int rejected_angle = 0;
};

/// ref_px[i] <-> cur_px[i], both cameras with intrinsics K; X_cur = T_cur_ref X_ref.
TriangulationResult triangulate(const std::vector<cv::Point2d>& ref_px,
                                const std::vector<cv::Point2d>& cur_px, const Eigen::Matrix3d& K,
                                const Eigen::Isometry3d& T_cur_ref, const TriangulationOptions& options);

/// Minimises the summed squared reprojection error of X over every view j
/// (pixel px[j] of camera T_cam_X[j], intrinsics K) by Gauss-Newton from X0.
/// Returns false (X untouched) when a view sees the point behind it or the system is
/// degenerate. `max_reprojection_px` gets the largest residual at the result.
bool refine_point(const std::vector<Eigen::Isometry3d>& T_cam_X, const std::vector<Eigen::Vector2d>& px,
                  const Eigen::Matrix3d& K, int iterations, Eigen::Vector3d& X,
                  double* max_reprojection_px = nullptr);

/// Standard deviation of X along the ray from camera `ray_from` (index into T_cam_X),
/// per 1 px of isotropic image noise in every view, from the Gauss-Newton information
/// sum J^T J at X (first-order covariance); units of X. Infinity when singular.
double range_sigma_per_px(const std::vector<Eigen::Isometry3d>& T_cam_X, const Eigen::Matrix3d& K,
                          const Eigen::Vector3d& X, std::size_t ray_from = 0);

/// Largest angle between the rays from the camera centres of T_cam_X to X [deg].
double max_ray_angle_deg(const std::vector<Eigen::Isometry3d>& T_cam_X, const Eigen::Vector3d& X);

struct ScaleLink {
  bool valid = false;
  double scale = 1.0;  ///< multiply the new pair's units by this to get the previous pair's
  int common = 0;      ///< tracks seen by both pairs
  double mad = 0;      ///< median absolute deviation of the log-ratios
};

/// Relative scale from the depths of the same keyframe features in two reconstructions:
/// z_prev[kp] (previous pair, in the shared keyframe's frame) and z_new[kp] (new pair,
/// same keyframe, its own units). Median of z_prev / z_new over common keypoints.
ScaleLink link_scale(const std::unordered_map<int, double>& z_prev,
                     const std::unordered_map<int, double>& z_new, int min_common);

}  // namespace rgbdflow::colour
