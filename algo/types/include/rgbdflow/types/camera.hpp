// The one camera model of rgbdflow: a pinhole camera with its resolution
// (rectified images, no distortion). Header-only, Eigen only.
#pragma once

#include <Eigen/Core>

namespace rgbdflow {

/// Pinhole camera (no distortion after rectification). Pixel centres at integer
/// coordinates: u = fx * x / z + cx.
struct PinholeCamera {
  int width = 0;   ///< [px]
  int height = 0;  ///< [px]
  double fx = 0;   ///< [px]
  double fy = 0;   ///< [px]
  double cx = 0;   ///< [px]
  double cy = 0;   ///< [px]

  [[nodiscard]] Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  /// Eq. (1) of the enhanced-mapping method: pixel + depth -> camera point.
  [[nodiscard]] Eigen::Vector3d back_project(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
  /// The same camera at another resolution (intrinsics scaled).
  [[nodiscard]] PinholeCamera scaled(int new_width, int new_height) const;
};

inline PinholeCamera PinholeCamera::scaled(int new_width, int new_height) const {
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  return {new_width, new_height, fx * sx, fy * sy, (cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5};
}

}  // namespace rgbdflow
