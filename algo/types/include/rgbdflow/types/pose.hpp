// Poses: a stamped absolute camera pose, a relative motion between two frames, and
// the pose of a camera looking at a point. Header-only, Eigen only.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

namespace rgbdflow {

/// A camera pose with its timestamp, e.g. one trajectory sample.
struct PoseStamped {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  double stamp_s = 0;
  bool valid = true;   ///< false: the estimator failed for this frame
  std::string status;  ///< why, when not valid
};

/// Relative motion between two frames: T_ref_cur maps points of `cur` into `ref`.
struct RelativePose {
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();
  std::uint64_t ref_seq = 0;
  std::uint64_t cur_seq = 0;
  bool up_to_scale = false;  ///< translation is a unit direction (SFM)
  bool valid = true;
  std::string status;
  int inliers = 0;
  double residual = 0;  ///< method-specific RMS residual
  /// Information of T_ref_cur (depth tracking: J^T W J of the final ICP iteration,
  /// [1/rad^2, 1/m^2] up to the residual variance), perturbation exp(xi) T_ref_cur with
  /// xi = (rotation, translation); zero = not given.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  /// The frame the measurement was made against, when that is not ref_seq (depth
  /// tracking to a keyframe: the keyframe's seq; the motion from it is one measurement,
  /// and T_ref_cur with `information` is that measurement expressed from ref_seq);
  /// kSameAsRef otherwise.
  static constexpr std::uint64_t kSameAsRef = ~std::uint64_t{0};
  std::uint64_t measured_from_seq = kSameAsRef;
};

/// T_world_camera of a camera at `eye` looking at `target`: the optical axis (z) towards
/// `target`, the image's y axis down, i.e. roughly along -`up`.
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                 const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();  // looking along `up`
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace rgbdflow
