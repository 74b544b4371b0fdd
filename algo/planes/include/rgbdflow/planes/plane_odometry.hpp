// Plane odometry of a stream of frames (what the plane_odometry node runs): the planes
// of each frame tracked against the reference frame by PlaneOdometry, with colour
// keypoints lifted onto the planes (plane_points.hpp) as point matches for the motion
// the planes leave open. Keeps the reference frame's lifted keypoints and its seq.
//   per frame: planes with fewer than min_plane_inliers pixels are dropped, weight =
//   flatness (area / RMS); a gated frame (Quality::gated) is only predicted; with
//   keypoints, lift them onto this frame's planes and match them (brute force, ratio
//   test, mutual check) against the reference frame's.
#pragma once

#include <cstdint>

#include "rgbdflow/planes/plane_motion.hpp"
#include "rgbdflow/planes/plane_points.hpp"
#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/planes.hpp"
#include "rgbdflow/types/pose.hpp"
#include "rgbdflow/types/quality.hpp"

namespace rgbdflow::planes {

struct PointSupportOptions {
  std::int64_t min_plane_inliers = 0;  ///< planes with fewer pixels are not tracked [px]
  double match_ratio = 0.8;            ///< keypoint matching: Lowe ratio (mutual check on)
  LiftOptions lift;
};

/// One tracked frame: its pose in the first frame's camera (world) and its motion
/// against the reference frame. Both invalid when rejected or gated.
struct OdometryStep {
  PoseStamped pose;       ///< T_world_camera; status "gated: <quality status>" when gated
  RelativePose relative;  ///< T_ref_cur; inliers = plane matches + point inliers
};

class PlanePointOdometry {
 public:
  explicit PlanePointOdometry(const MotionOptions& motion = {}, const OdometryOptions& policy = {},
                              const PointSupportOptions& points = {});
  /// Tracks frame `seq`. `quality` (may be null): a gated frame is only predicted.
  /// `features` (may be null): keypoints of the same frame; their `frame` gives
  /// T_color_depth and the depth check (identity and no check without it).
  OdometryStep track(const Planes& planes, const Quality* quality, const Features* features,
                     std::uint64_t seq);

 private:
  PlaneOdometry odo_;
  PointSupportOptions o_;
  colour::MatchOptions match_;
  LiftedFeatures ref_points_;  ///< keypoints of the reference frame on its planes
  std::uint64_t ref_seq_ = 0;
};

}  // namespace rgbdflow::planes
