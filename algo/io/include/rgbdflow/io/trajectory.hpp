// TUM RGB-D trajectory files ("timestamp tx ty tz qx qy qz qw", '#' comments,
// commas or tabs accepted as separators like the TUM scripts) and the TUM
// timestamp association (associate.py).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/io/io_result.hpp"

namespace rgbdflow::io {

struct TimedPose {
  double stamp_s = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

struct TrajectoryReadResult : IoResult {
  std::vector<TimedPose> poses;  ///< in file order
  std::vector<int> lines;        ///< 1-based file line of each pose
};

struct TrajectoryReadOptions {
  bool require_sorted = false;  ///< strictly increasing timestamps, else an error naming the line
  bool skip_malformed = false;  ///< malformed lines become warnings instead of an error
};

TrajectoryReadResult read_tum_trajectory(const std::string& path, const TrajectoryReadOptions& options = {});
/// Writes "t tx ty tz qx qy qz qw" lines (stamp and values with 9 decimals), with an
/// optional '#' comment header. Creates the parent directory.
IoResult write_tum_trajectory(const std::string& path, const std::vector<TimedPose>& poses,
                              const std::string& comment = "");
std::string format_tum_line(const TimedPose& pose);

/// TUM associate.py: every pair (a, b) with |a - (b + offset)| < max_difference,
/// sorted by difference (then a, then b), taken greedily when both are unused;
/// returned sorted by a. Indices into `first` / `second` (need not be sorted).
std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<double>& first,
                                                           const std::vector<double>& second, double offset_s,
                                                           double max_difference_s);

/// Pose at time t from a trajectory sorted by time: linear in translation, slerp in
/// rotation between the two bracketing samples; an endpoint within tolerance_s of t
/// is used as is; nullopt outside the covered time span (beyond tolerance) or when
/// the bracketing samples are farther apart than max_gap_s (<= 0: no limit).
std::optional<Eigen::Isometry3d> interpolate_pose(const std::vector<TimedPose>& sorted, double t_s,
                                                  double tolerance_s, double max_gap_s = 0);

}  // namespace rgbdflow::io
