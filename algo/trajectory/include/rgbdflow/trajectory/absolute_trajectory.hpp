// Absolute camera trajectory for every frame (eq. 11 of the enhanced-mapping method):
// keyframe poses from SFM, scaled (eqs. 3-5) and registered into the depth world frame
// (eqs. 6-7); frames between keyframes chained from their keyframe by the ICP motion.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rgbdflow/trajectory/pose_graph.hpp"
#include "rgbdflow/types/pose.hpp"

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
  ///    graph_keyframe_frames frames, the last frame, the keyframes depth tracking aligned
  ///    to) and the registered SFM keyframes, with depth edges between consecutive
  ///    vertices (the tracked motion, its covariance from the alignments it is made of:
  ///    tracked()) and colour edges between consecutive SFM keyframes
  ///    of a chain (scaled five-point motion); frames in between follow the tracked motion,
  ///    bracketed between the two solved vertices.
  enum class Final { kEq11, kPoseGraph };
  /// The streaming trajectory (take_ready): each frame composed with what the colour
  /// chain had answered up to the first registration message at or after it (valid or
  /// not), never with what arrived later, so that the output does not depend on timing:
  ///  kPoseGraph: the pose graph of recompose_final over the data up to that answer (the
  ///    streaming output converges to the final one);
  ///  kEq11: eq. 11 (compose) with the registrations up to that answer.
  enum class Streaming { kEq11, kPoseGraph };
  /// When a streaming frame leaves:
  ///  kCovered: once the first registration message at or after it has come (the frames
  ///    between two colour keyframes are then bracketed between both; the latency is
  ///    the wait for the next keyframe's answer);
  ///  kAnswered: once the colour chain has answered everything up to it
  ///    (set_answered_upto: it has passed the frame, and every keyframe pair up to it
  ///    has its registration message): a frame with an answer of its own gets the pose
  ///    graph over the data up to it, every other frame the last such frame's pose
  ///    composed with the depth motion since (forward, no bracket). The latency is the
  ///    colour chain's processing of the frame itself;
  ///  kAdaptive: as kAnswered while depth tracking since the last solved frame observes
  ///    every translation direction (degenerate_translation is zero: the forward motion is
  ///    as good as the graph's), as kCovered from the first frame where it does not (a
  ///    corridor's slide along its axis waits for the next keyframe's answer, which
  ///    corrects it). All three are deterministic.
  enum class Release { kCovered, kAnswered, kAdaptive };
  Mode mode = Mode::kSfm;
  Streaming streaming = Streaming::kPoseGraph;  ///< kSfm: eq. 11; kIcp: the depth (ICP) trajectory unchanged
  Between between = Between::kBracket;
  Release release = Release::kCovered;
  int max_lag_frames = 30;  ///< a frame waits at most this many frames for a registered keyframe
  Final final_mode = Final::kPoseGraph;
  int graph_keyframe_frames = 10;  ///< a depth vertex every this many frames
  /// Loop closures in the streaming solves too (each then waits for the loop answers up to
  /// its colour answer); false: in the final pose graph only. A closure moves frames
  /// already emitted, which the streaming output cannot take back: the frames after it
  /// jump to the corrected past (measured on kitchen-300: docs/benchmarks/main-job.md).
  bool streaming_loops = false;
  /// Depth edge of one frame: information = ICP J^T W J / (inliers * depth_sigma_m^2);
  /// frames without one (fallbacks): isotropic depth_sigma_m (rotation: per metre).
  double depth_sigma_m = 0.003;
  double colour_sigma_m = 0.01;   ///< translation sigma of a colour edge [m]
  double colour_sigma_deg = 0.5;  ///< rotation sigma of a colour edge [deg]
  /// The translation of a colour edge in every direction (true), or only on the
  /// directions depth tracking leaves degenerate between its keyframes (false: as the
  /// feature edges, degenerate_share; none there: the edge holds the rotation alone).
  bool colour_full_translation = false;
  /// The colour edges' sigmas from their residuals against the rest of the graph
  /// (variance component estimation, PoseGraphOptions::weight_rounds; rotation and
  /// translation apart, the depth, loop and feature edges the reference), in the final
  /// graph only (as the loop edges: a streaming solve has neither, and without the loops
  /// a colour rotation bias shared by the chain is not seen): this many rounds, each a
  /// least-squares solve and the estimate; 0: colour_sigma_m / _deg as given. The
  /// factors are in FinalReport::result.sigma_factors.
  int colour_weight_rounds = 1;
  /// Diagnostic, never for a result: each colour edge takes the ground truth's relative
  /// rotation between its keyframes (where both have one, add_ground_truth) instead of the
  /// SFM chain's; counted in FinalReport::colour_rotations_from_gt. It measures how much of
  /// the final trajectory's error the colour rotations' own error explains.
  bool diagnostic_gt_colour_rotation = false;
  /// Also an edge from each chain's origin keyframe to every registered keyframe of the
  /// chain (eq. 11 relative to the origin: the Besl registration included).
  bool registration_edges = false;
  /// Consistency gate of colour edges against depth tracking: an edge whose discrepancy
  /// with the tracked motion over the same frames exceeds the chi-square quantile of
  /// 1 - colour_gate_p for 6 degrees of freedom, in the metric of the two covariances
  /// summed (tracked_chained(): every frame's alignment composed; + the colour sigmas), is refused;
  /// so is a whole chain whose accepted edges sum beyond the quantile for 6 n degrees of
  /// freedom (a scale error biases every edge of a chain a little). 0 = no gate.
  double colour_gate_p = 1e-3;
  /// The same gate for loop edges: a closure whose discrepancy with the tracked motion
  /// between its two frames exceeds the 6-dof chi-square quantile of 1 - loop_gate_p, in
  /// the metric of the composed ICP covariance plus the closure's own, is refused (a
  /// wrong closure: a similar-looking place elsewhere). 0 = no gate.
  double loop_gate_p = 1e-3;
  /// The same gate for feature edges (feature_motion: a frame against its colour keyframe
  /// from keypoints with depth). 0 = no gate.
  double feature_gate_p = 1e-3;
  /// The translation directions depth tracking leaves degenerate between two frames: a
  /// direction whose share of an alignment's translation information (an eigenvalue of
  /// the translation block of J^T J over its trace: for point-to-plane, the share of the
  /// normals' energy along it) is below this, in any alignment between them, or any frame
  /// there without an alignment. Feature edges constrain only those directions (where
  /// there is none the edge is left out and counted, FinalReport::feature_edges_depth_observed),
  /// and the colour and feature gates leave them open (gate_bound()); loop gates do not.
  /// 1 = every direction, always; 0 = none.
  double degenerate_share = 0.03;
  PoseGraphOptions graph;
};

/// What the final pose graph did (kPoseGraph).
/// The options' choices by name, for parameters (the default first).
inline std::vector<std::pair<std::string, TrajectoryOptions::Between>> between_names() {
  return {{"bracket", TrajectoryOptions::Between::kBracket},
          {"forward", TrajectoryOptions::Between::kForward}};
}
inline std::vector<std::pair<std::string, TrajectoryOptions::Streaming>> streaming_names() {
  return {{"pose_graph", TrajectoryOptions::Streaming::kPoseGraph},
          {"eq11", TrajectoryOptions::Streaming::kEq11}};
}
inline std::vector<std::pair<std::string, TrajectoryOptions::Final>> final_names() {
  return {{"pose_graph", TrajectoryOptions::Final::kPoseGraph}, {"eq11", TrajectoryOptions::Final::kEq11}};
}
inline std::vector<std::pair<std::string, TrajectoryOptions::Release>> release_names() {
  return {{"covered", TrajectoryOptions::Release::kCovered},
          {"answered", TrajectoryOptions::Release::kAnswered},
          {"adaptive", TrajectoryOptions::Release::kAdaptive}};
}

struct FinalReport {
  bool graph = false;  ///< the pose graph ran
  PoseGraphResult result;
  int vertices = 0;
  int depth_frames_with_information =
      0;  ///< ICP alignments summed into the depth edges (one shared by two consecutive edges counts twice)
  int colour_edges_refused = 0;          ///< by the consistency gate, edge by edge
  int chains_refused = 0;                ///< by the gate over a chain's edges
  int colour_edges_used = 0;             ///< in the graph after the gate
  int colour_rotations_from_gt = 0;      ///< TrajectoryOptions::diagnostic_gt_colour_rotation
  int loop_edges = 0;                    ///< loop closures in the graph
  int loop_edges_refused = 0;            ///< by the consistency gate
  int feature_edges = 0;                 ///< feature motions (frame against its keyframe) in the graph
  int feature_edges_refused = 0;         ///< by the consistency gate
  int feature_edges_depth_observed = 0;  ///< left out: depth tracking observes every direction of their span
  /// ICP alignments with a translation direction below degenerate_share of their
  /// translation information, and the smallest such share of any alignment (1 = none)
  int depth_weak_alignments = 0;
  double depth_weakest_share = 1;
  /// The final graph's edges against the ground truth, by kind, where both of an edge's
  /// frames carry one (AbsoluteTrajectory::add_ground_truth): a check on the edge
  /// weights. Keys: "colour edges", "depth tracking over their spans" (the tracked motion
  /// composed over each colour edge's frames), "loop edges", "feature edges".
  struct GtErrors {
    std::vector<double> translation_m, rotation_deg;
    /// Per edge, where the graph weighs its rotation by a covariance (colour: the colour
    /// sigma as given; depth tracking: the tracked motion's): the rotation error's
    /// normalised square per axis, e^T C^-1 e / 3. A mean near 1 says the covariance fits
    /// the errors; below 1 it is too wide, above too narrow.
    std::vector<double> rotation_nees;
  };
  std::map<std::string, GtErrors> gt_edge_errors;
  std::vector<std::string> refusals;  ///< the reason of each refusal
  std::vector<std::string> loops;     ///< each loop edge and its discrepancy with depth tracking
  [[nodiscard]] std::string summary() const;
  [[nodiscard]] std::string gt_summary() const;  ///< gt_edge_errors in one line; empty without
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
  /// The true pose of a frame (depth camera -> world), for FinalReport::gt_edge_errors only:
  /// nothing is placed by it.
  void add_ground_truth(std::uint64_t seq, const Eigen::Isometry3d& T_world_camera) {
    gt_[seq] = T_world_camera;
  }
  /// The information of the depth motion that reached frame `seq` from the previous
  /// depth frame (ICP J^T W J, rotation first, left perturbation in that frame) and the
  /// inliers it was summed over; `measured_from`: the frame the alignment was made
  /// against (a keyframe), when not the previous frame.
  void add_depth_information(std::uint64_t seq, const Information6d& information, int inliers,
                             std::uint64_t measured_from = RelativePose::kSameAsRef);
  /// The same from a depth tracker's RelativePose (icp.relative): cur_seq, information,
  /// inliers, measured_from_seq; invalid ones are ignored.
  void add_depth_motion(const RelativePose& r);
  /// A keyframe's pose in the SFM frame `chain` (SFM chains are registered separately).
  void add_keyframe(std::uint64_t seq, const Eigen::Isometry3d& T_sfm_camera,
                    const std::string& chain = "sfm");
  [[nodiscard]] bool has_keyframe(std::uint64_t seq) const { return keyframes_.count(seq) != 0; }
  /// One depth measurement: frame seq against frame `from` (the previous frame, or the
  /// keyframe it was aligned to), its information in `from`'s frame.
  struct DepthStep {
    std::uint64_t from = 0;
    Information6d information = Information6d::Identity();
    bool measured = false;  ///< from ICP; else the isotropic depth_sigma_m
  };
  [[nodiscard]] DepthStep depth_step(std::uint64_t seq) const;
  /// The tracked motion T_a_b and its covariance (in a's frame) from the depth
  /// measurements: the two chains of measurements from a and b back to the frame they
  /// share, independent of each other (frame-to-keyframe tracking: one measurement per
  /// frame against its keyframe, not a sum over the frames in between).
  struct Tracked {
    Eigen::Isometry3d T_a_b = Eigen::Isometry3d::Identity();
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
    int measured = 0;  ///< steps with ICP information
  };
  [[nodiscard]] Tracked tracked(std::uint64_t a, std::uint64_t b) const;
  /// The same motion with the pessimistic covariance of the consistency gate: every
  /// frame's alignment from a to b an independent error, composed frame by frame (as
  /// frame-to-frame tracking would be). An alignment that failed without being detected
  /// (a corridor's repeated structure: a keyframe aligned one period off) breaks the
  /// Gaussian model of tracked(); the gate refuses colour only against this bound.
  [[nodiscard]] Tracked tracked_chained(std::uint64_t a, std::uint64_t b) const;
  /// What the consistency gates compare colour and feature edges with:
  /// tracked_chained(), its translation open (kOpenVariance_m2) along the directions of
  /// P, degenerate_translation(a, b) (the caller has it already).
  [[nodiscard]] Tracked gate_bound(std::uint64_t a, std::uint64_t b, const Eigen::Matrix3d& P) const;
  static constexpr double kOpenVariance_m2 = 1e6;  ///< (1 km)^2: no bound
  /// The projector onto the translation directions (in frame a) that depth tracking leaves
  /// degenerate between frames a and b (TrajectoryOptions::degenerate_share);
  /// zero where it observes every direction.
  [[nodiscard]] Eigen::Matrix3d degenerate_translation(std::uint64_t a, std::uint64_t b) const;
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
  /// A registration message that carried no registration (besl found none): the colour
  /// chain has answered up to `seq`. set_registration counts as an answer too. Answers
  /// must come in seq order.
  void add_answer(std::uint64_t seq);
  /// The depth information (icp.relative) has arrived up to `seq` (valid or not); with
  /// wait_for_information, an answer is used only once the information reached it.
  void add_information_upto(std::uint64_t seq) { info_upto_ = seq; }
  void set_wait_for_information(bool wait) { wait_info_ = wait; }
  /// A loop closure (loop_closure): T_ref_cur between the depth cameras of frames
  /// ref_seq < cur_seq with its ICP information (J^T W J over `inliers`, as for
  /// add_depth_information). Both frames become pose-graph vertices once their depth poses
  /// are in, joined by a robust "loop" edge weighted like one tracked frame (information
  /// per inlier / depth_sigma_m^2), in the final graph and in every streaming solve over
  /// data up to at least cur_seq. Returns false (and keeps nothing) without information.
  bool add_loop(std::uint64_t ref_seq, std::uint64_t cur_seq, const Eigen::Isometry3d& T_ref_cur,
                const Information6d& information, int inliers);
  /// The loop closures have answered up to `seq` (valid or not); with wait_for_loops, an
  /// answer is used only once they reached it (so that a streaming solve over the data up
  /// to it has every loop up to it, whatever the timing).
  void add_loops_upto(std::uint64_t seq) { loops_upto_ = seq; }
  void set_wait_for_loops(bool wait) { wait_loops_ = wait; }
  /// A feature motion (feature_motion): T_ref_cur between the depth cameras of a colour
  /// keyframe ref_seq < cur_seq and a later frame from matched keypoints with depth, with
  /// its information (sum of J^T J over `inliers` keypoint pairs) and the inliers' RMS
  /// residual. In every solve over data up to at least cur_seq, where depth tracking
  /// leaves a translation direction between the two frames degenerate
  /// (TrajectoryOptions::degenerate_share), both frames become vertices, joined by a
  /// robust "feature" edge on those directions only: the marginal translation
  /// information of one keypoint pair at max(rms, depth_sigma_m) (the rotation from near
  /// keypoints alone is weaker than the colour chain's and the ICP's), gated by
  /// feature_gate_p against gate_bound(). Returns false (and keeps nothing) without
  /// information.
  bool add_feature_motion(std::uint64_t ref_seq, std::uint64_t cur_seq, const Eigen::Isometry3d& T_ref_cur,
                          const Information6d& information, int inliers, double rms_m);
  /// The feature motions have answered up to `seq`; with wait_for_features an answer is
  /// used only once they reached it (every streaming solve has all of them up to it).
  void add_features_upto(std::uint64_t seq) { features_upto_ = seq; }
  void set_wait_for_features(bool wait) { wait_features_ = wait; }
  /// Streaming frames released by max_lag_frames before the colour chain answered
  /// (their pose depends on timing: the fallback of a colour chain that lags).
  [[nodiscard]] int lag_releases() const { return lag_releases_; }
  [[nodiscard]] int streaming_solves() const { return streaming_solves_; }
  /// Release::kAnswered, kAdaptive: the colour chain has answered every frame up to `seq` (no
  /// registration message at or below it is still to come). Only moves forward.
  void set_answered_upto(std::int64_t seq) { answered_upto_ = std::max(answered_upto_, seq); }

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
  static constexpr std::uint64_t kAll = ~std::uint64_t{0};
  /// Eq. 11 with the keyframes and registrations up to seq `upto`.
  TrajectorySample compose(std::uint64_t seq, std::uint64_t upto = kAll) const;
  /// The pose graph over the data up to `upto`; its samples of the frames in [from, upto].
  std::vector<TrajectorySample> solve_graph(std::uint64_t from, std::uint64_t upto, FinalReport& rep) const;
  /// Frames in [from, upto] as the streaming option composes them with the data up to `upto`.
  std::vector<TrajectorySample> streaming(std::uint64_t from, std::uint64_t upto);
  [[nodiscard]] const SfmToWorld* registration_upto(const std::string& chain, std::uint64_t upto) const;
  [[nodiscard]] bool usable(std::uint64_t keyframe_seq, std::uint64_t upto = kAll) const;
  /// Some chain has a registration received for a seq up to `upto`.
  [[nodiscard]] bool registered_upto(std::uint64_t upto) const;
  [[nodiscard]] Eigen::Isometry3d world_pose_of_keyframe(std::uint64_t keyframe_seq,
                                                         std::uint64_t upto = kAll) const;
  TrajectoryOptions options_;
  std::map<std::uint64_t, std::pair<double, Eigen::Isometry3d>> depth_;  ///< seq -> (stamp, ICP pose)
  struct DepthInfo {
    Information6d per_inlier;  ///< ICP information per inlier, of T_prev_cur
    std::uint64_t measured_from = RelativePose::kSameAsRef;
    /// Its translation directions below degenerate_share (sum of v v^T, in the frame it
    /// was measured in) and its smallest share: computed once, when it arrives.
    Eigen::Matrix3d weak = Eigen::Matrix3d::Zero();
    double weakest_share = 1;
  };
  std::map<std::uint64_t, DepthInfo> depth_info_;  ///< seq -> its depth measurement
  std::map<std::uint64_t, Eigen::Isometry3d> gt_;  ///< seq -> ground truth, for the report only
  struct Keyframe {
    Eigen::Isometry3d T_sfm_camera;
    std::string chain;
  };
  std::map<std::uint64_t, Keyframe> keyframes_;
  std::map<std::string, SfmToWorld> registrations_;                     ///< chain -> its latest similarity
  std::map<std::string, std::map<std::uint64_t, SfmToWorld>> history_;  ///< chain -> seq -> similarity
  std::set<std::uint64_t> answers_;  ///< registration messages not yet used for streaming
  std::optional<std::uint64_t> last_answer_;
  std::optional<std::uint64_t> info_upto_;
  bool wait_info_ = false;
  struct Loop {
    Eigen::Isometry3d T_ref_cur;
    Information6d information;  ///< per inlier
  };
  std::map<std::pair<std::uint64_t, std::uint64_t>, Loop> loops_;  ///< (ref, cur) -> closure
  std::optional<std::uint64_t> loops_upto_;
  bool wait_loops_ = false;
  std::map<std::pair<std::uint64_t, std::uint64_t>, Loop> features_;  ///< (keyframe, frame) -> motion
  std::optional<std::uint64_t> features_upto_;
  bool wait_features_ = false;
  int lag_releases_ = 0, streaming_solves_ = 0;
  Eigen::Isometry3d T_sfmcam_camera_ = Eigen::Isometry3d::Identity();
  std::optional<std::uint64_t> emitted_upto_;
  std::int64_t answered_upto_ = -1;
  /// Release::kAnswered, kAdaptive: the last frame placed by a streaming solve and its pose; the
  /// frames after it follow the depth motion from it.
  std::optional<std::pair<std::uint64_t, Eigen::Isometry3d>> anchor_;
  /// Release::kAnswered, kAdaptive: frames after the last emitted one up to `upto` (those
  /// with a depth pose), forward from anchor_; kAdaptive stops before the first frame
  /// whose depth motion since anchor_ is degenerate.
  void emit_forward(std::uint64_t upto, std::vector<TrajectorySample>& out);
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
