// Point support of plane odometry: colour keypoints lifted onto the planes of their
// depth frame, and descriptor matches of two such sets as 3-D point matches.
//   lift: the viewing ray of keypoint x in the colour camera, r = K_c^-1 (u, v, 1),
//   meets plane (n, d) (depth frame, mapped into the colour frame) at lambda r with
//   lambda = -d_c / (n_c . r); the point is kept when it projects into the depth image
//   onto a pixel labelled with that plane (and its 3x3 neighbourhood too: keypoints on
//   plane borders are ambiguous) and, with depth, within max_depth_residual_m of the
//   measured depth and not hidden from the colour camera (no depth pixel in front of,
//   and none missing on, the ray's projection: the depth camera may see a plane behind
//   an object through the baseline's parallax); the nearest such plane wins.
//   the max_points strongest survivors are kept;
//   match: ratio test + mutual nearest neighbours (matcher algorithms).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/features/matching.hpp"
#include "rgbdflow/planes/plane_motion.hpp"
#include "rgbdflow/types/camera.hpp"

namespace rgbdflow::planes {

struct PlaneGeometry {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, depth frame
  double d = 0;                                       ///< n . p + d = 0 [m]
  int label = 0;                                      ///< value in the label image
};

struct LiftOptions {
  int border_px = 1;                   ///< every pixel within this distance must carry the plane's label [px]
  double max_depth_residual_m = 0.05;  ///< measured depth vs the plane point, when depth is given [m]
  int max_points =
      300;  ///< keep the strongest (SIFT response) lifted keypoints; 0: all (matching cost ~ n^2)
};

/// Keypoints lying on planes, with their 3-D points on the planes.
struct LiftedFeatures {
  std::vector<Eigen::Vector3d> points;  ///< depth-camera frame [m]
  std::vector<int> plane;               ///< index into the planes given
  std::vector<int> keypoint;            ///< index of the source keypoint
  cv::Mat descriptors;                  ///< one row per lifted keypoint
  [[nodiscard]] std::size_t size() const { return points.size(); }
};

/// `labels`: CV_16UC1 of the depth image; `depth`: CV_32FC1 [m] or empty (no depth check).
LiftedFeatures lift_features(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& descriptors,
                             const PinholeCamera& color_camera, const Eigen::Isometry3d& T_color_depth,
                             const std::vector<PlaneGeometry>& planes, const cv::Mat& labels,
                             const PinholeCamera& depth_camera, const cv::Mat& depth,
                             const LiftOptions& options = {});

/// Descriptor matches of cur against ref as point matches (ref point, cur point).
std::vector<PointMatch> match_lifted(const LiftedFeatures& ref, const LiftedFeatures& cur,
                                     const colour::MatchOptions& options);

}  // namespace rgbdflow::planes
