// Trajectory accuracy as the TUM RGB-D benchmark defines it.
//
// ATE (evaluate_ate.py): associate ground truth and estimate by timestamp
// (associate.py: |t_gt - (t_est + offset)| < max_difference, greedy by difference),
// align the estimated positions to the ground-truth positions in closed form
// (Horn / Umeyama: SVD of the cross-covariance, reflection guarded, optionally with
// a scale), then e_i = || p_gt,i - (s R p_est,i + t) ||; RMSE = sqrt(mean e_i^2).
//
// RPE (evaluate_rpe.py, --fixed_delta): for each estimated pose i, j = the pose
// whose index (frame number, or time in seconds) is closest to index_i + delta;
// pairs with j = the last pose are dropped (as the script does). Ground-truth poses
// are the nearest in time (rejected beyond twice the median ground-truth period).
//   E_ij = ((Q_j^-1 Q_i)_scaled)^-1 (P_j^-1 P_i), Q = estimate, P = ground truth;
//   trans = ||translation(E_ij)||, rot = arccos(clamp((trace(R(E_ij)) - 1) / 2)).
// Both scripts key trajectories by timestamp (a repeated stamp keeps the last line).
// Unlike the script, every pair is used (no random subsampling above 10000 pairs).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rgbdflow/io/trajectory.hpp"

namespace rgbdflow::eval {

using io::TimedPose;

enum class Alignment { kNone, kRigid, kSimilarity };
const char* alignment_name(Alignment a);

struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;  ///< std: population (numpy.std)
};
ErrorStats error_stats(const std::vector<double>& errors);

/// data ≈ scale * R * model + t, least squares (Umeyama 1991 = Horn 1987 closed form).
struct PointAlignment {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
};
PointAlignment align_points(const std::vector<Eigen::Vector3d>& model,
                            const std::vector<Eigen::Vector3d>& data, bool with_scale);

struct AteOptions {
  Alignment alignment = Alignment::kRigid;
  double offset_s = 0.0;           ///< added to estimate stamps
  double max_difference_s = 0.02;  ///< association window [s]
};

struct AteResult {
  bool ok = false;
  std::string error;
  Alignment alignment = Alignment::kRigid;
  PointAlignment T_gt_est;       ///< applied to estimated positions
  ErrorStats stats;              ///< over errors_m [m]
  std::vector<double> errors_m;  ///< per associated pair, in gt time order
  std::vector<double> gt_stamps_s, est_stamps_s;
  std::vector<Eigen::Vector3d> gt_xyz, est_xyz_aligned;
};
AteResult evaluate_ate(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                       const AteOptions& options = {});

enum class DeltaUnit { kFrames, kSeconds };
const char* delta_unit_name(DeltaUnit u);

struct RpeOptions {
  double delta = 1.0;
  DeltaUnit unit = DeltaUnit::kFrames;
  double offset_s = 0.0;  ///< added to estimate stamps
  double scale = 1.0;     ///< applied to estimated relative translations
};

struct RpeResult {
  bool ok = false;
  std::string error;
  RpeOptions options;
  ErrorStats trans_m;  ///< [m]
  ErrorStats rot_deg;  ///< [deg]
  std::vector<double> trans_errors_m;
  std::vector<double> rot_errors_rad;
  std::vector<std::array<double, 4>> stamps;  ///< est_i, est_j, gt_i, gt_j [s]
};
RpeResult evaluate_rpe(const std::vector<TimedPose>& gt, const std::vector<TimedPose>& est,
                       const RpeOptions& options = {});

/// evaluate_rpe.py's find_closest_index on a sorted list (its binary search, tie rules included).
std::size_t find_closest_index(const std::vector<double>& sorted, double t);

/// Timestamp-keyed copy sorted by time; a repeated stamp keeps the later pose (Python dict).
std::vector<TimedPose> as_dict(const std::vector<TimedPose>& poses);

}  // namespace rgbdflow::eval
