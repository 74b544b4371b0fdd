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
//     TrackResult r = tracker.track(depth_m, intrinsics);
//     // r.T_world_camera, r.source, r.status
//   }
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "icp/algo/projective_icp.hpp"

namespace rgbdflow::vdb {
class TsdfVolume;
}

namespace rgbdflow::mapping {

enum class TrackReference { kFrame, kKeyframe, kModel };
/// "frame" / "keyframe" / "model".
const char* track_reference_name(TrackReference r);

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

struct TrackerOptions {
  TrackReference reference = TrackReference::kModel;
  IcpOptions icp;                 ///< pyramid and Gauss-Newton options (all references)
  bool constant_velocity = true;  ///< predict with the last motion (else: the last pose)
  bool fallback_to_frame = true;  ///< model rejected -> try frame-to-frame before the prediction
  // Keyframe reference
  double keyframe_translation_m = 0.10;             ///< new keyframe beyond this [m]
  double keyframe_rotation_rad = 5.0 * M_PI / 180;  ///< new keyframe beyond this [rad]
  double keyframe_min_inlier_share = 0.6;           ///< new keyframe when the share drops below
  // Model reference (sparse TSDF)
  double model_voxel_m = 0.01;       ///< [m]
  double model_truncation_m = 0.04;  ///< [m]
  double model_depth_max_m = 4.0;    ///< depth fused and ray-cast up to this [m]
  float model_max_weight = 64.0f;    ///< running-average weight cap (lets the model follow)
  /// Ray-cast hits below this share of the frame's valid pixels: the model does not
  /// cover the view (e.g. fast motion into unseen space) -> fallback.
  double model_min_coverage = 0.3;
  // Validation of an alignment (every reference)
  double min_inlier_share = 0.3;                  ///< associations / valid source pixels at level 0
  double max_rms_m = 0.02;                        ///< RMS point-to-plane residual of the inliers [m]
  double max_correction_m = 0.10;                 ///< |t| of prediction^-1 * result [m]
  double max_correction_rad = 10.0 * M_PI / 180;  ///< angle of prediction^-1 * result [rad]
  /// Replaces align_projective (e.g. PCL GICP for method: gicp); same contract.
  std::function<IcpResult(const DepthPyramid& cur, const DepthPyramid& ref, const Eigen::Isometry3d& guess)>
      align;
};

struct TrackResult {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  bool valid = false;  ///< false: the pose is the constant-velocity prediction
  TrackSource source = TrackSource::kFirst;
  std::string status;  ///< "ok", or what was rejected and why
  IcpResult icp;       ///< the accepted alignment (or the last one tried)
  /// Metric T_prev_cur from the previous frame's pose to this one.
  Eigen::Isometry3d T_prev_cur = Eigen::Isometry3d::Identity();
  bool fused = false;                  ///< integrated into the model (reference: model)
  double raycast_ms = 0, fuse_ms = 0;  ///< wall time of the model ray-cast and fusion [ms]
};

struct TrackerCounts {
  std::int64_t frames = 0;
  std::int64_t model = 0, keyframe = 0, frame = 0;  ///< accepted per reference
  std::int64_t fallback_frame = 0;                  ///< model rejected, frame-to-frame used
  std::int64_t fallback_velocity = 0;               ///< constant-velocity prediction used
  std::int64_t model_low_coverage = 0;              ///< model rejections: ray-cast coverage
  std::int64_t rejected_icp = 0;                    ///< ICP status (overlap, conditioning)
  std::int64_t rejected_inliers = 0, rejected_rms = 0, rejected_jump = 0;
  std::int64_t keyframes = 0;
  /// "frames 300: model 290, fallback frame 8 (...), ..." for logs and reports.
  [[nodiscard]] std::string summary() const;
};

class DepthTracker {
 public:
  explicit DepthTracker(const TrackerOptions& options);
  ~DepthTracker();
  DepthTracker(const DepthTracker&) = delete;
  DepthTracker& operator=(const DepthTracker&) = delete;

  /// Tracks one CV_32FC1 depth frame [m]. The first frame gets T_world_first.
  TrackResult track(const cv::Mat& depth_m, const DepthIntrinsics& intrinsics,
                    const Eigen::Isometry3d& T_world_first = Eigen::Isometry3d::Identity());

  [[nodiscard]] const TrackerCounts& counts() const { return counts_; }
  [[nodiscard]] const TrackerOptions& options() const { return opt_; }
  /// The fused model (reference: model), else nullptr.
  [[nodiscard]] const vdb::TsdfVolume* model() const { return model_.get(); }

  /// Checks an alignment whose prediction was T_guess; empty string when accepted,
  /// else the reason (and the matching rejection counter is incremented).
  std::string validate(const IcpResult& r, const Eigen::Isometry3d& T_guess);

 private:
  IcpResult align(const DepthPyramid& cur, const DepthPyramid& ref, const Eigen::Isometry3d& guess) const;
  void fuse(const cv::Mat& depth_m, const DepthIntrinsics& k, const Eigen::Isometry3d& T_world_camera);

  TrackerOptions opt_;
  TrackerCounts counts_;
  std::unique_ptr<vdb::TsdfVolume> model_;
  DepthPyramid cur_, prev_, key_, model_view_;  ///< swapped, buffers reused
  bool started_ = false;
  Eigen::Isometry3d T_world_prev_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_key_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  ///< T_prev_cur of the last frame
};

}  // namespace rgbdflow::mapping
