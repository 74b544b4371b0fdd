// The trajectory stage of the enhanced-mapping method (section 3.4.4): the streams of
// depth (ICP) poses, keyframe tie points (SFM poses, far SFM points), registrations and
// frames, in any order, composed by eq. 11 (AbsoluteTrajectory) into the absolute pose
// of every frame, plus the output clouds: the frames' depth placed with those poses and
// the registered SFM points beyond the depth range.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "rgbdflow/trajectory/absolute_trajectory.hpp"
#include "rgbdflow/types/cloud.hpp"
#include "rgbdflow/types/report.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow/types/sfm.hpp"

namespace rgbdflow::mapping {

struct CloudOptions {
  double cloud_voxel_m = 0.02;  ///< voxel of the output clouds [m]
  int depth_stride = 4;         ///< pixel stride of the depth cloud
  double depth_max_m = 10.0;    ///< farther depth is not put in the depth cloud [m]
  /// Also place every frame's depth at its streaming pose as it leaves (the depth cloud of
  /// depth_points() before finish()). With the pose-graph final trajectory the output at
  /// end of stream is the submaps moved by it and the streaming cloud is not needed, so it
  /// is kept only when asked for here; with `final: eq11` it is the output and always kept.
  bool streaming_cloud = false;
};

/// The "trajectory" report (JSON + Markdown): the final pose graph's vertices and edges,
/// the consistency gate's refusals with their reasons, the streaming solves and the
/// frames released by the lag bound.
Report trajectory_report(const FinalReport& final_report, const AbsoluteTrajectory& trajectory);
/// One line per gate refusal, and one for frames released by the lag bound (if any).
std::vector<std::string> trajectory_warnings(const FinalReport& final_report,
                                             const AbsoluteTrajectory& trajectory);

class TrajectoryBuilder {
 public:
  TrajectoryBuilder(const TrajectoryOptions& trajectory, const CloudOptions& cloud);
  /// The same with the pose graph's options given apart (trajectory.graph replaced).
  TrajectoryBuilder(TrajectoryOptions trajectory, const PoseGraphOptions& graph, const CloudOptions& cloud)
      : TrajectoryBuilder((trajectory.graph = graph, trajectory), cloud) {}

  /// A frame (depth cloud and colour-depth extrinsics): placed when its pose is known.
  void add_frame(std::uint64_t seq, std::shared_ptr<const RgbdFrame> frame);
  void add_depth_pose(std::uint64_t seq, double stamp_s, const Eigen::Isometry3d& T_world_camera);
  /// The ICP information of the depth motion to frame `seq` (see AbsoluteTrajectory).
  void add_depth_motion(const RelativePose& r) { traj_.add_depth_motion(r); }
  /// A depth motion (icp.relative) arrived for frame `seq`, valid or not.
  void add_information_upto(std::uint64_t seq) { traj_.add_information_upto(seq); }
  /// A loop closure message (loop_closure.loop) with sequence number `seq`: a valid one
  /// becomes a loop edge (AbsoluteTrajectory::add_loop); valid or not, the loop answers
  /// reach `seq`.
  void add_loop(std::uint64_t seq, const RelativePose& loop) {
    if (loop.valid)
      traj_.add_loop(loop.ref_seq, loop.cur_seq, loop.T_ref_cur, loop.information, loop.inliers);
    traj_.add_loops_upto(seq);
  }
  /// A feature motion message (feature_motion.motion) with sequence number `seq`: a valid
  /// one becomes a feature edge (AbsoluteTrajectory::add_feature_motion); valid or not,
  /// the feature answers reach `seq`.
  void add_feature_motion(std::uint64_t seq, const RelativePose& m) {
    if (m.valid)
      traj_.add_feature_motion(m.ref_seq, m.cur_seq, m.T_ref_cur, m.information, m.inliers, m.residual);
    traj_.add_features_upto(seq);
  }
  /// Which inputs the streaming trajectory waits for (those connected): the depth
  /// information, the loop and feature-motion answers up to each colour answer, and a
  /// frame (the colour-depth extrinsics) before the first registration is used (at end
  /// of stream: the extrinsics so far).
  void set_waits(bool information, bool frames, bool loops = false, bool features = false) {
    traj_.set_wait_for_information(information);
    traj_.set_wait_for_loops(loops);
    traj_.set_wait_for_features(features);
    wait_frames_ = frames;
  }
  [[nodiscard]] const AbsoluteTrajectory& trajectory() const { return traj_; }
  /// Tie points of keyframe pair (ref, cur), received with sequence number `seq`. The
  /// SFM frame of a chain is the colour camera of its first keyframe (identity pose).
  void add_tie_points(std::uint64_t seq, const TiePoints& ties);
  /// The registration of the tie points of `seq` (besl: scaled SFM -> the chain's metric
  /// frame), used once those tie points and the chain origin's depth pose are known.
  void add_registration(std::uint64_t seq, const Registration& registration);

  /// The tie points input is complete up to `seq` (Context::input_complete_upto): the
  /// colour chain has passed every frame up to it. With TrajectoryOptions::Release::
  /// kAnswered, a frame leaves once this has passed it and every keyframe pair up to it
  /// has its registration message.
  void set_colour_progress(std::int64_t seq) { tie_complete_ = std::max(tie_complete_, seq); }

  /// Frames whose pose will not improve, in seq order (`flush`: all); their depth goes
  /// into the depth cloud.
  std::vector<TrajectorySample> take_ready(bool flush);
  /// Every frame again, composed with the final registrations.
  [[nodiscard]] std::vector<TrajectorySample> recompose_all() const { return traj_.recompose_all(); }
  /// At end of stream: the final trajectory (eq. 11 again, or the pose graph); with the
  /// pose graph, depth_points() from then on is the submaps moved by it.
  std::vector<TrajectorySample> finish(FinalReport* report = nullptr);
  /// Scaled, registered SFM points beyond the depth range, world frame, voxel-averaged.
  [[nodiscard]] PointCloud sfm_points();
  /// Depth points of every placed frame, world frame, voxel-averaged, coloured: placed
  /// with the streaming poses (CloudOptions::streaming_cloud, or the eq. 11 final
  /// trajectory), or after finish() with the pose graph, the submaps (the
  /// frames of each block of graph_keyframe_frames frames, voxel-averaged in the frame of
  /// its first frame by the tracked motion) each moved by its first frame's final pose.
  [[nodiscard]] PointCloud depth_points() const;
  [[nodiscard]] std::size_t submaps() const { return submaps_.size(); }

  /// Registrations waiting for their tie points or the origin's depth pose.
  [[nodiscard]] std::size_t pending_registrations() const { return pending_reg_.size(); }

 private:
  void resolve_registrations(bool flush);
  void add_depth(const RgbdFrame& f, const Eigen::Isometry3d& T_world_camera, VoxelCloud& cloud) const;
  void add_to_submap(std::uint64_t seq, const RgbdFrame& f);
  /// The frame's depth at its streaming pose into depth_cloud_ and into its submap.
  void place(std::uint64_t seq, const RgbdFrame& f, const Eigen::Isometry3d& T_world_camera);

  TrajectoryOptions options_;
  AbsoluteTrajectory traj_;
  CloudOptions cloud_;
  VoxelCloud sfm_cloud_, depth_cloud_;
  Eigen::Isometry3d T_color_depth_ = Eigen::Isometry3d::Identity();
  bool have_extrinsics_ = false, wait_frames_ = false;
  std::map<std::uint64_t, std::shared_ptr<const RgbdFrame>> frames_;  ///< waiting for their pose
  std::map<std::uint64_t, Eigen::Isometry3d> emitted_;                ///< poses already given out
  std::set<std::string> chains_;
  std::map<std::string, std::uint64_t> origin_;  ///< chain -> its first keyframe
  std::map<std::uint64_t, std::string> chain_of_;
  std::map<std::uint64_t, Registration> pending_reg_;
  std::set<std::uint64_t> tie_seqs_;            ///< seqs of the tie points received
  std::int64_t tie_complete_ = -1;              ///< set_colour_progress
  std::optional<std::uint64_t> resolved_upto_;  ///< the last registration message handed to traj_
  std::map<std::string, std::vector<Eigen::Vector3d>> far_points_;
  std::optional<std::uint64_t> first_seq_;
  /// One block's depth points in the frame of its first frame: voxel-averaged in `open`
  /// while the block fills; once a frame of the block after next is placed, kept as its
  /// voxels' means (15 bytes each instead of a hash node per voxel). A frame that arrives
  /// later still for a kept block goes into `open` again and is kept beside the means.
  struct Submap {
    explicit Submap(double voxel_m) : open(voxel_m) {}
    VoxelCloud open;
    std::vector<Eigen::Vector3f> xyz;
    std::vector<std::array<std::uint8_t, 3>> rgb;
  };
  void keep_means(Submap& s) const;
  std::map<std::uint64_t, Submap> submaps_;           ///< first frame of the block -> its points
  std::uint64_t kept_upto_ = 0;                       ///< blocks before this are kept as means
  std::map<std::uint64_t, Eigen::Isometry3d> final_;  ///< after finish() with the pose graph
};

}  // namespace rgbdflow::mapping
