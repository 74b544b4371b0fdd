// Space intersection of tie points (linear DLT, Hartley-Zisserman 12.2) for a keyframe
// pair with known relative pose, plus the relative scale between two pairs that share
// a keyframe (from the depths of common tracks), used to chain pairs into one SFM frame.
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
