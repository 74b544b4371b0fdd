// Payloads between colour motion (SFM) and the scale / registration stages of the
// enhanced-mapping method: tie points paired with depth points.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow {

/// Corresponding point sets of one keyframe pair (or an accumulated window):
/// sfm[i] (triangulated from colour, SFM frame, arbitrary scale) and depth[i]
/// (back-projected from the registered depth image, eq. 1, metric) are the same
/// physical point. Consumed by `pauta` (scale) and `besl` (rigid transform).
struct TiePoints {
  std::vector<Eigen::Vector3d> sfm;    ///< SFM frame, up to scale
  std::vector<Eigen::Vector3d> depth;  ///< depth frame named by depth_frame [m]
  std::string sfm_frame = "sfm";
  std::string depth_frame = "camera";
  std::uint64_t ref_seq = 0;  ///< keyframe pair (ref, cur)
  std::uint64_t cur_seq = 0;
  /// Pose of the current keyframe in the SFM frame (up to scale), for eq. 11.
  Eigen::Isometry3d T_sfm_cur = Eigen::Isometry3d::Identity();
  /// Triangulated points without a depth partner (e.g. beyond the depth range), SFM frame.
  std::vector<Eigen::Vector3d> sfm_only;
};

/// Global scale between two point sets (Pauta / 3-sigma rule), eqs. 3-5.
struct ScaleEstimate {
  double scale = 1.0;                                   ///< isotropic: depth ≈ scale * sfm distance
  Eigen::Vector3d scale_xyz = Eigen::Vector3d::Ones();  ///< per-axis (eq. 5), when enabled
  bool per_axis = false;
  bool valid = false;
  std::string status;
  int ratios_used = 0;
  int inliers = 0;
  double sigma = 0;
  int iterations = 0;
};

/// Rigid transform between scaled SFM points and depth points (Besl-McKay), eqs. 6-7.
struct Registration {
  Eigen::Isometry3d T_depth_sfm = Eigen::Isometry3d::Identity();
  double scale = 1.0;  ///< applied to SFM points before T_depth_sfm
  bool valid = false;
  std::string status;
  struct Iteration {
    double threshold_m = 0;
    int iteration = 0;
    int check_points = 0;
    Eigen::Vector3d mean_abs_error_m = Eigen::Vector3d::Zero();  ///< X, Y, Z
  };
  std::vector<Iteration> iterations;  ///< the paper's Table 2
};

}  // namespace rgbdflow
