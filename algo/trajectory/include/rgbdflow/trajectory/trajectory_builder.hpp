// The trajectory stage of the enhanced-mapping method (section 3.4.4): the streams of
// depth (ICP) poses, keyframe tie points (SFM poses, far SFM points), registrations and
// frames, in any order, composed by eq. 11 (AbsoluteTrajectory) into the absolute pose
// of every frame, plus the output clouds: the frames' depth placed with those poses and
// the registered SFM points beyond the depth range.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "rgbdflow/trajectory/absolute_trajectory.hpp"
#include "rgbdflow/types/cloud.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow/types/sfm.hpp"

namespace rgbdflow::mapping {

struct CloudOptions {
  double cloud_voxel_m = 0.02;  ///< voxel of the output clouds [m]
  int depth_stride = 4;         ///< pixel stride of the depth cloud
  double depth_max_m = 10.0;    ///< farther depth is not put in the depth cloud [m]
};

class TrajectoryBuilder {
 public:
  TrajectoryBuilder(const TrajectoryOptions& trajectory, const CloudOptions& cloud);

  /// A frame (depth cloud and colour-depth extrinsics): placed when its pose is known.
  void add_frame(std::uint64_t seq, std::shared_ptr<const RgbdFrame> frame);
  void add_depth_pose(std::uint64_t seq, double stamp_s, const Eigen::Isometry3d& T_world_camera);
  /// Tie points of keyframe pair (ref, cur), received with sequence number `seq`. The
  /// SFM frame of a chain is the colour camera of its first keyframe (identity pose).
  void add_tie_points(std::uint64_t seq, const TiePoints& ties);
  /// The registration of the tie points of `seq` (besl: scaled SFM -> the chain's metric
  /// frame), used once those tie points and the chain origin's depth pose are known.
  void add_registration(std::uint64_t seq, const Registration& registration);

  /// Frames whose pose will not improve, in seq order (`flush`: all); their depth goes
  /// into the depth cloud.
  std::vector<TrajectorySample> take_ready(bool flush);
  /// Every frame again, composed with the final registrations.
  [[nodiscard]] std::vector<TrajectorySample> recompose_all() const { return traj_.recompose_all(); }
  /// Scaled, registered SFM points beyond the depth range, world frame, voxel-averaged.
  [[nodiscard]] PointCloud sfm_points();
  /// Depth points of every placed frame, world frame, voxel-averaged, coloured.
  [[nodiscard]] PointCloud depth_points() const;

  /// Registrations waiting for their tie points or the origin's depth pose.
  [[nodiscard]] std::size_t pending_registrations() const { return pending_reg_.size(); }

 private:
  void resolve_registrations();
  void add_depth(const RgbdFrame& f, const Eigen::Isometry3d& T_world_camera);

  AbsoluteTrajectory traj_;
  CloudOptions cloud_;
  VoxelCloud sfm_cloud_, depth_cloud_;
  Eigen::Isometry3d T_color_depth_ = Eigen::Isometry3d::Identity();
  std::map<std::uint64_t, std::shared_ptr<const RgbdFrame>> frames_;  ///< waiting for their pose
  std::map<std::uint64_t, Eigen::Isometry3d> emitted_;                ///< poses already given out
  std::set<std::string> chains_;
  std::map<std::string, std::uint64_t> origin_;  ///< chain -> its first keyframe
  std::map<std::uint64_t, std::string> chain_of_;
  std::map<std::uint64_t, Registration> pending_reg_;
  std::map<std::string, std::vector<Eigen::Vector3d>> far_points_;
};

}  // namespace rgbdflow::mapping
