// The keyframe gate of the colour-motion stage: decides, before detection, which frames
// become colour keyframes, so that only keyframes are detected and matched (the frames
// between them are placed by depth tracking downstream). A new keyframe when
//  - the share of the keyframe's corners still tracked by pyramidal Lucas-Kanade from
//    frame to frame drops below `min_tracked_share` (the cheap counterpart of the
//    matcher's SIFT "tracked share"; Shi-Tomasi corners, Bouguet's KLT), or
//  - the share of the keyframe's depth samples that the current colour camera still
//    sees under the depth motion since the keyframe (ICP T_prev_cur) drops below
//    `min_overlap` (off by default), or
//  - `max_gap` frames have passed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::colour {

struct KeyframeGateOptions {
  double min_tracked_share = 0.7;  ///< new keyframe when tracked / keyframe corners drop below; 0 = off
  int max_corners = 300;           ///< Shi-Tomasi corners detected on a keyframe
  double corner_quality = 0.01;    ///< minimum corner response relative to the best (goodFeaturesToTrack)
  double min_corner_distance_px = 10.0;  ///< between corners [px]
  int klt_window_px = 21;                ///< Lucas-Kanade window side [px]
  int klt_levels = 3;                    ///< KLT pyramid levels (1 = full resolution only)
  double min_overlap = 0.0;  ///< new keyframe when the predicted depth overlap drops below (0..1); 0 = off
  int max_gap = 30;          ///< ... or after this many frames since the keyframe (0 = off) [frames]
  int min_gap = 1;           ///< never sooner than this many frames [frames]
  int sample_step_px = 16;   ///< depth samples of the keyframe every N pixels in u and v [px]
  double max_depth_m = 0.0;  ///< samples farther than this are not used; 0 = all [m]
  bool detect_on_invalid = true;  ///< min_overlap > 0 and no valid depth motion: a keyframe (counted)
};

/// Predicted overlap: the share of `points_kf` (keyframe depth-camera frame [m]) that lie
/// in front of the colour camera of the current frame and project inside its image.
/// T_cur_kf maps keyframe depth-camera points to the current depth-camera frame.
/// Empty `points_kf` gives 0.
[[nodiscard]] double predicted_overlap(const std::vector<Eigen::Vector3d>& points_kf,
                                       const Eigen::Isometry3d& T_cur_kf, const PinholeCamera& color_camera,
                                       const Eigen::Isometry3d& T_color_depth);

/// Depth samples of `frame` every `step_px` pixels, back-projected into its depth-camera
/// frame (eq. 1); zero / non-finite depth and depth beyond max_depth_m (if > 0) skipped.
[[nodiscard]] std::vector<Eigen::Vector3d> depth_samples(const RgbdFrame& frame, int step_px,
                                                         double max_depth_m);

/// State: the keyframe's depth samples and the depth motion T_kf_cur accumulated since.
class KeyframeGate {
 public:
  /// Throws std::invalid_argument on options out of range.
  explicit KeyframeGate(const KeyframeGateOptions& options);

  /// One frame in sequence order with its depth motion T_prev_cur (null or invalid: not
  /// known; used only with min_overlap > 0). Returns the decision for this frame. A
  /// keyframe without corners (no colour, no texture) counts as fully tracked.
  [[nodiscard]] DetectDecision add(std::uint64_t seq, const RgbdFrame& frame, const RelativePose* relative);

  [[nodiscard]] int keyframes() const { return keyframes_; }
  [[nodiscard]] int invalid_motions() const { return invalid_motions_; }  ///< relatives not usable

 private:
  void make_keyframe(const RgbdFrame& frame, const cv::Mat& grey, std::uint64_t seq);
  [[nodiscard]] double track(const cv::Mat& grey);

  KeyframeGateOptions o_;
  bool have_keyframe_ = false;
  std::uint64_t keyframe_seq_ = 0;
  std::vector<Eigen::Vector3d> points_kf_;
  cv::Mat prev_grey_;                 ///< the previous frame, for frame-to-frame KLT
  std::vector<cv::Point2f> corners_;  ///< the keyframe's corners still tracked, in prev_grey_
  std::size_t keyframe_corners_ = 0;
  Eigen::Isometry3d T_kf_cur_ = Eigen::Isometry3d::Identity();
  int keyframes_ = 0;
  int invalid_motions_ = 0;
};

}  // namespace rgbdflow::colour
