// Payloads of the colour-motion stage (section 3.3 of the enhanced-mapping method):
// SIFT features of one frame and descriptor matches between two keyframes.
// The five_point output is rgbdflow::RelativePose (types/rgbd.hpp, up_to_scale = true);
// the triangulation output is rgbdflow::TiePoints (types/sfm.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow {

/// Keypoints and descriptors of one colour image.
struct Features {
  std::vector<cv::KeyPoint> keypoints;  ///< colour-image pixels (pixel centres at integers)
  cv::Mat descriptors;                  ///< CV_32F, one row per keypoint (128 for SIFT)
  int image_width = 0;                  ///< [px] of the colour image
  int image_height = 0;                 ///< [px]
  PinholeCamera camera;                 ///< colour camera intrinsics
  std::uint64_t seq = 0;                ///< sequence number of the source frame
  /// The source frame, shared (not copied), so later stages reach the depth image of
  /// a keyframe without keeping their own copy. May be null (e.g. features from a file).
  std::shared_ptr<const RgbdFrame> frame;
  /// false: the detector skipped this frame on purpose (sift `stride`), so it has no
  /// keypoints and cannot become a keyframe; true: detected (possibly zero keypoints).
  bool detected = true;

  [[nodiscard]] std::size_t size() const { return keypoints.size(); }
};

/// Whether the colour front end detects features on a frame: the keyframe gate's
/// decision, made before detection from the depth motion (features/keyframe_gate.hpp).
struct DetectDecision {
  std::uint64_t seq = 0;       ///< sequence number of the source frame
  bool detect = false;         ///< true: detect (the frame is a new colour keyframe)
  double tracked_share = 1.0;  ///< keyframe corners still tracked (KLT) / keyframe corners
  double overlap = 1.0;        ///< predicted share of the keyframe's depth samples in view
  int gap = 0;                 ///< frames since the current keyframe
  std::string reason;          ///< why detect ("first frame", "tracked share 0.62 < 0.70", ...), else ""
};

/// One correspondence: keypoint `ref` of the reference keyframe <-> keypoint `cur`.
struct Match {
  int ref = -1;          ///< index into ref Features::keypoints
  int cur = -1;          ///< index into cur Features::keypoints
  float distance = 0.f;  ///< descriptor L2 distance
};

/// Matches of the current frame against the reference keyframe. The matcher emits one
/// Matches per input frame; `keyframe` says whether cur became the new keyframe. Only
/// keyframe pairs carry motion worth estimating; downstream stages emit an invalid
/// RelativePose ("not a keyframe") for the others so joins by seq never wait.
struct Matches {
  std::uint64_t ref_seq = 0;
  std::uint64_t cur_seq = 0;
  std::vector<Match> matches;           ///< after the ratio test and (optional) mutual check
  std::shared_ptr<const Features> ref;  ///< reference keyframe features (null for the first frame)
  std::shared_ptr<const Features> cur;  ///< current frame features
  bool keyframe = false;                ///< cur is a new keyframe: (ref, cur) is a keyframe pair
  bool valid = true;                    ///< false: nothing to estimate (first frame, no features)
  std::string status;                   ///< why, when not valid; or the keyframe reason
  // Statistics of the matching stages.
  int candidates = 0;        ///< cur keypoints queried (each with its 2 nearest neighbours)
  int after_ratio = 0;       ///< passing Lowe's ratio test
  int after_mutual = 0;      ///< also passing the mutual check (= after_ratio when off)
  double tracked_share = 0;  ///< matches / best matches since the keyframe (keyframe criterion)
};

}  // namespace rgbdflow
