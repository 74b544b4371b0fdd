// Poses: a stamped absolute camera pose and a relative motion between two frames.
// Header-only, Eigen only.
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
  /// Depth tracking (icp): J^T W J of the accepted alignment against its reference
  /// (rotation first, then translation, left perturbation in the reference frame), summed
  /// over `inliers`; zero when unknown. Not carried over DDS.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
};

}  // namespace rgbdflow
