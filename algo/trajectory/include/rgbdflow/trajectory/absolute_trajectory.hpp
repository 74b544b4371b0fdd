// Absolute camera trajectory for every frame (eq. 11 of the enhanced-mapping method):
// keyframe poses from SFM, scaled (eqs. 3-5) and registered into the depth world frame
// (eqs. 6-7); frames between keyframes chained from their keyframe by the ICP motion.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rgbdflow/trajectory/pose_graph.hpp"

namespace rgbdflow::mapping {

/// The similarity that takes SFM coordinates into the depth world frame:
/// x_world = T_world_sfm * (scale_xyz ⊙ x_sfm).
struct SfmToWorld {
  Eigen::Isometry3d T_world_sfm = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale_xyz = Eigen::Vector3d::Ones();

  [[nodiscard]] Eigen::Vector3d point(const Eigen::Vector3d& x_sfm) const {
    return T_world_sfm * x_sfm.cwiseProduct(scale_xyz);
  }
  /// Eq. 11: R_world_cam = R * R_sfm_cam, c_world = R (S ⊙ c_sfm) + t.
  [[nodiscard]] Eigen::Isometry3d pose(const Eigen::Isometry3d& T_sfm_camera) const {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = T_world_sfm.linear() * T_sfm_camera.linear();
    out.translation() = point(T_sfm_camera.translation());
    return out;
  }
};

struct TrajectoryOptions {
  enum class Mode { kSfm, kIcp };
  /// How frames between two registered keyframes are placed.
  ///  kForward: eq. 11 as written, the ICP motion from the preceding keyframe only; the
  ///    ICP drift since that keyframe stays (along a corridor, where point-to-plane ICP
  ///    is degenerate, up to 0.2 m after 7 frames: measured).
  ///  kBracket: the same, plus the discrepancy between the ICP motion and the SFM motion
  ///    from keyframe k to the next keyframe k' spread over the frames in between in
  ///    proportion to time: the least-squares solution of the pose chain k..k' with
  ///    both keyframes fixed by SFM and equally weighted ICP steps (first order). At k'
  ///    it equals k's SFM pose; a frame after the last registered keyframe is placed
  ///    forward.
  enum class Between { kForward, kBracket };
  /// The final trajectory (recompose_final, `trajectory.final_pose`):
  ///  kEq11: every frame composed again by eq. 11 with the final registrations;
  ///  kPoseGraph: the keyframe pose graph (PoseGraph) over depth keyframes (every
  ///    graph_keyframe_frames frames, the last frame) and the registered SFM keyframes,
  ///    with depth edges between consecutive vertices (the tracked motion, information
  ///    from the ICP normal equations) and colour edges between consecutive SFM keyframes
  ///    of a chain (scaled five-point motion); frames in between follow the tracked motion,
  ///    bracketed between the two solved vertices.
  enum class Final { kEq11, kPoseGraph };
  Mode mode = Mode::kSfm;  ///< kSfm: eq. 11; kIcp: the depth (ICP) trajectory unchanged
  Between between = Between::kBracket;
  int max_lag_frames = 30;  ///< a frame waits at most this many frames for a registered keyframe
  Final final_mode = Final::kPoseGraph;
  int graph_keyframe_frames = 10;  ///< a depth vertex every this many frames
  /// Depth edge of one frame: information = ICP J^T W J / (inliers * depth_sigma_m^2);
  /// frames without one (fallbacks): isotropic depth_sigma_m (rotation: per metre).
  double depth_sigma_m = 0.003;
  double colour_sigma_m = 0.01;   ///< translation sigma of a colour edge [m]
  double colour_sigma_deg = 0.5;  ///< rotation sigma of a colour edge [deg]
  /// Also an edge from each chain's origin keyframe to every registered keyframe of the
  /// chain (eq. 11 relative to the origin: the Besl registration included).
  bool registration_edges = false;
  PoseGraphOptions graph;
};

/// What the final pose graph did (kPoseGraph).
struct FinalReport {
  bool graph = false;  ///< the pose graph ran
  PoseGraphResult result;
  int vertices = 0;
  int depth_frames_with_information = 0;  ///< frames whose depth edge used the ICP information
  [[nodiscard]] std::string summary() const;
};

struct TrajectorySample {
  std::uint64_t seq = 0;
  double stamp_s = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::string source;  ///< "sfm:<keyframe seq>", "sfm:<k>-<k'>" (bracketed) or "icp" (no registered keyframe)
};

/// Streaming composition: feed depth poses, SFM keyframe poses and registrations in any
/// order; take_ready() returns the frames whose pose will not improve, in seq order.
class AbsoluteTrajectory {
 public:
  explicit AbsoluteTrajectory(TrajectoryOptions options = {}) : options_(options) {}

  void add_depth_pose(std::uint64_t seq, double stamp_s, const Eigen::Isometry3d& T_world_camera);
  /// The information of the depth motion that reached frame `seq` (ICP J^T W J, rotation
  /// first, left perturbation in the reference frame) and the inliers it was summed over.
  void add_depth_information(std::uint64_t seq, const Information6d& information, int inliers);
  /// A keyframe's pose in the SFM frame `chain` (SFM chains are registered separately).
  void add_keyframe(std::uint64_t seq, const Eigen::Isometry3d& T_sfm_camera,
                    const std::string& chain = "sfm");
  [[nodiscard]] bool has_keyframe(std::uint64_t seq) const { return keyframes_.count(seq) != 0; }
  /// The depth (ICP) pose of a frame, when it has arrived.
  [[nodiscard]] std::optional<Eigen::Isometry3d> depth_pose(std::uint64_t seq) const {
    const auto it = depth_.find(seq);
    if (it == depth_.end()) return std::nullopt;
    return it->second.second;
  }
  /// The registration of `chain`, received for keyframe `seq`; it replaces earlier ones of
  /// that chain (with an accumulating window it is the best estimate so far). Frames up
  /// to `seq` become ready.
  void set_registration(std::uint64_t seq, const std::string& chain, const SfmToWorld& sfm_to_world);

  /// Frames ready to emit; `flush` emits everything still pending.
  std::vector<TrajectorySample> take_ready(bool flush = false);
  /// Every frame received so far, composed again with the current (latest) registrations:
  /// the trajectory as it would have been with the final estimates from the start.
  [[nodiscard]] std::vector<TrajectorySample> recompose_all() const;
  /// The final trajectory: recompose_all() (Final::kEq11) or the pose graph's (kPoseGraph).
  [[nodiscard]] std::vector<TrajectorySample> recompose_final(FinalReport* report = nullptr) const;
  /// The pose of one frame with the current registration (nullopt without a depth pose).
  [[nodiscard]] std::optional<Eigen::Isometry3d> pose_of(std::uint64_t seq) const;

  [[nodiscard]] const SfmToWorld* registration(const std::string& chain) const;
  /// Rigid offset from the SFM camera to the output camera, applied after the similarity
  /// (e.g. T_color_depth when SFM tracks the colour camera and poses are of the depth camera).
  void set_camera_offset(const Eigen::Isometry3d& T_sfmcam_camera) { T_sfmcam_camera_ = T_sfmcam_camera; }

 private:
  TrajectorySample compose(std::uint64_t seq) const;
  [[nodiscard]] Information6d frame_information(std::uint64_t seq, bool* measured) const;
  [[nodiscard]] bool usable(std::uint64_t keyframe_seq) const;
  [[nodiscard]] Eigen::Isometry3d world_pose_of_keyframe(std::uint64_t keyframe_seq) const;
  TrajectoryOptions options_;
  std::map<std::uint64_t, std::pair<double, Eigen::Isometry3d>> depth_;  ///< seq -> (stamp, ICP pose)
  std::map<std::uint64_t, Information6d> depth_info_;  ///< seq -> ICP information per inlier
  struct Keyframe {
    Eigen::Isometry3d T_sfm_camera;
    std::string chain;
  };
  std::map<std::uint64_t, Keyframe> keyframes_;
  std::map<std::string, SfmToWorld> registrations_;  ///< chain -> similarity
  Eigen::Isometry3d T_sfmcam_camera_ = Eigen::Isometry3d::Identity();
  std::optional<std::uint64_t> registered_upto_;
  std::optional<std::uint64_t> emitted_upto_;
};

/// Sparse voxel grid keeping one averaged point (and colour) per voxel: bounded-memory
/// accumulation of the depth cloud and of the far SFM points.
class VoxelCloud {
 public:
  explicit VoxelCloud(double voxel_m) : voxel_m_(voxel_m) {}
  void add(const Eigen::Vector3d& p, const std::array<std::uint8_t, 3>* rgb = nullptr);
  void points(std::vector<Eigen::Vector3f>& xyz, std::vector<std::array<std::uint8_t, 3>>& rgb) const;
  [[nodiscard]] std::size_t size() const { return cells_.size(); }

 private:
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
    int n = 0;
  };
  double voxel_m_;
  std::unordered_map<std::uint64_t, Cell> cells_;
};

}  // namespace rgbdflow::mapping
