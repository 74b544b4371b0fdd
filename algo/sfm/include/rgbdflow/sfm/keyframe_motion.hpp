// Relative colour-camera motion of one keyframe pair, as the five_point stage computes
// it (section 3.3 of the enhanced-mapping method): depth-aided rejection of matches
// that contradict a metric prior (ICP), then the five-point estimate; and the chain
// of per-frame metric priors up to the keyframe.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/sfm/depth_lookup.hpp"
#include "rgbdflow/sfm/five_point.hpp"
#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/pose.hpp"

namespace rgbdflow::colour {

struct KeyframeMotionOptions {
  double prior_threshold_px = 8.0;  ///< depth-aided rejection threshold [px]; 0 = off
};

/// Pixel lists of the matched keypoints, ref and cur, in match order.
void matched_pixels(const Matches& m, std::vector<cv::Point2d>& ref_px, std::vector<cv::Point2d>& cur_px);

struct KeyframeMotion {
  RelativePose pose;  ///< colour camera T_ref_cur, unit translation; valid = false with the reason
  Matches inliers;    ///< the header fields of the input with the inlier matches (valid with the pose)
};

/// The motion of the pair `m`: invalid ("not a keyframe", or the matcher's status) unless
/// m is a valid keyframe pair. With `prior_T_ref_cur` (metric, depth camera) and the ref
/// keyframe's depth, matches whose ref depth point (eq. 1), moved by the prior and
/// projected into cur, land farther than prior_threshold_px are removed before RANSAC.
[[nodiscard]] KeyframeMotion estimate_keyframe_motion(const Matches& m,
                                                      const std::optional<Eigen::Isometry3d>& prior_T_ref_cur,
                                                      const FivePointOptions& five_point,
                                                      const KeyframeMotionOptions& options,
                                                      const DepthLookupOptions& depth);

/// Chains per-frame metric priors (ref = the previous frame, e.g. ICP) from the
/// keyframe to the current frame; a prior given against the keyframe directly is used
/// as it is. The chain restarts at every new keyframe.
class PriorChain {
 public:
  /// The prior T_ref_cur from m.ref_seq to m.cur_seq; nullopt when it cannot be formed
  /// (no prior, an invalid or up-to-scale one, or a gap in the chain).
  std::optional<Eigen::Isometry3d> add(const Matches& m, const RelativePose* prior);

 private:
  bool ok_ = false;
  std::uint64_t ref_seq_ = 0, last_seq_ = 0;
  Eigen::Isometry3d T_ref_last_ = Eigen::Isometry3d::Identity();
};

}  // namespace rgbdflow::colour
