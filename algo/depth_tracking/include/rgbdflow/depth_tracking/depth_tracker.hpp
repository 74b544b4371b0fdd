// Depth camera tracking with a choice of reference (section 3.4.1 of the
// enhanced-mapping method, extended by KinectFusion's frame-to-model tracking):
//
//   frame     frame-to-frame: each frame aligned to the previous one;
//   keyframe  frame-to-keyframe: aligned to a keyframe, replaced after a motion or
//             overlap threshold;
//   model     frame-to-model (Newcombe et al., ISMAR 2011): aligned to depth and
//             normals ray-cast at the predicted pose from a sparse TSDF (vdb::TsdfVolume)
//             into which every tracked frame is fused. The tracker owns that model: the
//             graph stays a DAG (the map node downstream fuses with the final poses).
//
// Every alignment is checked (validate(): ICP status and conditioning, inlier share,
// RMS residual, correction against the prediction). A rejected model alignment falls
// back to frame-to-frame, a rejected frame-to-frame alignment to the constant-velocity
// prediction; each use is counted (TrackerCounts) and named in TrackResult::status.
//
//   DepthTracker tracker(TrackerOptions{});
//   for (each depth frame) {
//     TrackResult r = tracker.track(depth_m, camera);
//     // r.T_world_camera, r.source, r.status
//   }
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/depth_tracking/pcl_registration.hpp"
#include "rgbdflow/depth_tracking/projective_icp.hpp"
#include "rgbdflow/types/pose.hpp"

namespace rgbdflow::vdb {
class TsdfVolume;
}

namespace rgbdflow::mapping {

enum class TrackReference { kFrame, kKeyframe, kModel };
/// Moves an information matrix of the perturbation exp(xi) T_a_c (xi = rotation,
/// translation) to exp(xi') T_b_c with T_b_c = T_b_a T_a_c: xi' = Ad(T_b_a) xi,
/// Lambda' = Ad^-T Lambda Ad^-1.
Eigen::Matrix<double, 6, 6> move_information(const Eigen::Matrix<double, 6, 6>& information_a,
                                             const Eigen::Isometry3d& T_b_a);

/// "frame" / "keyframe" / "model".
const char* track_reference_name(TrackReference r);
/// Every reference with its name.
std::vector<std::pair<std::string, TrackReference>> track_reference_names();

/// How two depth frames are aligned.
enum class TrackMethod {
  kProjective,  ///< align_projective on the depth pyramid (every reference)
  kGicp,        ///< PCL GICP on voxel-downsampled full-resolution points (frame / keyframe)
};
/// "projective" / "gicp" with their methods.
std::vector<std::pair<std::string, TrackMethod>> track_method_names();

/// Where a frame's pose came from.
enum class TrackSource {
  kFirst,             ///< the first frame (the anchor)
  kModel,             ///< frame-to-model alignment accepted
  kKeyframe,          ///< frame-to-keyframe alignment accepted
  kFrame,             ///< frame-to-frame alignment accepted (reference: frame)
  kFallbackFrame,     ///< model alignment rejected, frame-to-frame accepted instead
  kFallbackVelocity,  ///< every alignment rejected: the constant-velocity prediction
};
const char* track_source_name(TrackSource s);

using AlignFn = std::function<IcpResult(const DepthPyramid& cur, const DepthPyramid& ref,
                                        const Eigen::Isometry3d& guess)>;

struct TrackerOptions {
  TrackMethod method = TrackMethod::kProjective;
  TrackReference reference = TrackReference::kKeyframe;
  IcpOptions icp;                 ///< pyramid and Gauss-Newton options (kGicp: one level)
  PclRegistrationOptions gicp;    ///< method kGicp
  bool constant_velocity = true;  ///< predict with the last motion (else: the last pose)
  bool fallback_to_frame = true;  ///< model / keyframe rejected -> try frame-to-frame before the prediction
  // Keyframe reference: a new keyframe when any is exceeded
  double keyframe_translation_m = 0.10;    ///< [m]
  double keyframe_rotation_deg = 5.0;      ///< [deg]
  double keyframe_min_inlier_share = 0.6;  ///< new keyframe when the share drops below
  // Model reference (sparse TSDF)
  double model_voxel_m = 0.01;       ///< [m]
  double model_truncation_m = 0.04;  ///< [m]
  double model_depth_max_m = 4.0;    ///< depth fused and ray-cast up to this [m]
  float model_max_weight = 64.0f;    ///< running-average weight cap (lets the model follow)
  /// The model is ray-cast at this pyramid level and aligned to the frame's levels from
  /// it on (1: 320x240 of a VGA frame, the ray-cast a quarter of the full one).
  int model_level = 1;
  /// Ray-cast hits below this share of the frame's valid pixels: the model does not
  /// cover the view (e.g. fast motion into unseen space) -> fallback.
  double model_min_coverage = 0.3;
  // Validation of an alignment (every reference): beyond any, it is rejected
  double min_inlier_share = 0.3;     ///< associations / valid source pixels at level 0
  double max_rms_m = 0.02;           ///< RMS point-to-plane residual of the inliers [m]
  double max_correction_m = 0.10;    ///< |t| of prediction^-1 * result [m]
  double max_correction_deg = 10.0;  ///< angle of prediction^-1 * result [deg]
  /// Replaces the method's alignment (tests, benchmarks); same contract as align_projective.
  AlignFn align;
};

/// The alignment of method kGicp: pcl_register on the level-0 vertices, reported as an
/// IcpResult (inlier share 1: GICP reports none; rms_m = sqrt(fitness)). Throws
/// std::invalid_argument in a build without PCL.
AlignFn gicp_align(const PclRegistrationOptions& options);

struct TrackResult {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  bool valid = false;  ///< false: the pose is the constant-velocity prediction
  TrackSource source = TrackSource::kFirst;
  std::string status;  ///< "ok", or what was rejected and why
  IcpResult icp;       ///< the accepted alignment (or the last one tried)
  /// Metric T_prev_cur from the previous frame's pose to this one.
  Eigen::Isometry3d T_prev_cur = Eigen::Isometry3d::Identity();
  /// icp.information moved to the perturbation exp(xi) T_prev_cur (xi = rotation,
  /// translation): the information of T_prev_cur for a pose graph; zero on a fallback
  /// to the prediction.
  Eigen::Matrix<double, 6, 6> information_prev_cur = Eigen::Matrix<double, 6, 6>::Zero();
  /// This frame is the keyframe now (reference: keyframe; the first frame too): later
  /// frames are aligned to it.
  bool new_keyframe = false;
  bool fused = false;                  ///< integrated into the model (reference: model)
  double raycast_ms = 0, fuse_ms = 0;  ///< wall time of the model ray-cast and fusion [ms]
};

/// The metric motion of a tracked frame as a RelativePose from frame ref_seq to cur_seq
/// with its information (the first frame: not valid, "first frame"; a fallback: r.status).
/// `keyframe_seq`: the keyframe the frame was tracked against; it becomes
/// measured_from_seq when the alignment was to the keyframe (source kKeyframe).
RelativePose relative_pose(const TrackResult& r, std::uint64_t ref_seq, std::uint64_t cur_seq,
                           std::uint64_t keyframe_seq = RelativePose::kSameAsRef);

struct TrackerCounts {
  std::int64_t frames = 0;
  std::int64_t model = 0, keyframe = 0, frame = 0;  ///< accepted per reference
  std::int64_t fallback_frame = 0;                  ///< model rejected, frame-to-frame used
  std::int64_t fallback_velocity = 0;               ///< constant-velocity prediction used
  std::int64_t model_low_coverage = 0;              ///< model rejections: ray-cast coverage
  std::int64_t rejected_icp = 0;                    ///< ICP status (overlap, conditioning)
  std::int64_t rejected_inliers = 0, rejected_rms = 0, rejected_jump = 0;
  std::int64_t keyframes = 0;
  /// Frames whose pose did not come from the configured reference (fallbacks used).
  [[nodiscard]] std::int64_t fallbacks() const { return fallback_frame + fallback_velocity; }
  /// "frames 300: model 290, fallback frame 8 (...), ..." for logs and reports.
  [[nodiscard]] std::string summary() const;
};

class DepthTracker {
 public:
  explicit DepthTracker(const TrackerOptions& options);
  ~DepthTracker();
  DepthTracker(const DepthTracker&) = delete;
  DepthTracker& operator=(const DepthTracker&) = delete;

  /// Tracks one CV_32FC1 depth frame [m] of `camera`. The first frame gets T_world_first
  /// (the anchor of the world frame).
  TrackResult track(const cv::Mat& depth_m, const PinholeCamera& camera,
                    const Eigen::Isometry3d& T_world_first = Eigen::Isometry3d::Identity());
  /// No frame tracked yet: the next one is the anchor.
  [[nodiscard]] bool first() const { return !started_; }

  [[nodiscard]] const TrackerCounts& counts() const { return counts_; }
  /// "tracking summary (reference model): frames ..." for the end of a stream.
  [[nodiscard]] std::string summary() const;
  /// The options in effect (kGicp: one pyramid level, max_rms_m at least the GICP gate).
  [[nodiscard]] const TrackerOptions& options() const { return opt_; }
  /// The fused model (reference: model), else nullptr.
  [[nodiscard]] const vdb::TsdfVolume* model() const { return model_.get(); }

  /// Checks an alignment whose prediction was T_guess; empty string when accepted,
  /// else the reason (and the matching rejection counter is incremented).
  std::string validate(const IcpResult& r, const Eigen::Isometry3d& T_guess);

 private:
  IcpResult align(const DepthPyramid& cur, const DepthPyramid& ref, const Eigen::Isometry3d& guess,
                  int source_offset = 0) const;
  void fuse(const cv::Mat& depth_m, const PinholeCamera& k, const Eigen::Isometry3d& T_world_camera);

  TrackerOptions opt_;
  double max_correction_rad_;     ///< opt_.max_correction_deg [rad]
  double keyframe_rotation_rad_;  ///< opt_.keyframe_rotation_deg [rad]
  TrackerCounts counts_;
  std::unique_ptr<vdb::TsdfVolume> model_;
  DepthPyramid cur_, prev_, key_, model_view_;  ///< swapped, buffers reused
  bool started_ = false;
  Eigen::Isometry3d T_world_prev_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_key_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  ///< T_prev_cur of the last frame
};

}  // namespace rgbdflow::mapping
