// Metric motion of a frame against its colour keyframe from the matched keypoints alone:
// each match with a consistent depth at both ends (eq. 1 through the colour-depth
// lookup) is a pair of 3D points, and a seeded 3-point RANSAC with Horn's closed form
// (rigid/rigid_ransac.hpp) gives T_ref_cur between the two depth cameras. Texture pins
// the motion where the depth geometry does not: along a corridor the walls leave
// point-to-plane ICP free to slide, the keypoints on them do not. The pose graph joins
// keyframe and frame by this motion (trajectory input `feature_motion`).
//
//   FeatureMotionEstimator fm(options);
//   const FeatureMotion r = fm.estimate(matches);   // r.valid, r.T_ref_cur, r.information
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rgbdflow/sfm/depth_lookup.hpp"
#include "rgbdflow/types/features.hpp"

namespace rgbdflow::colour {

struct FeatureMotionOptions {
  double min_depth_m = 0.2;    ///< closer keypoint depth is not used [m]
  double max_depth_m = 4.0;    ///< farther keypoint depth is not used [m]
  double max_rel_step = 0.05;  ///< depth whose 3x3 neighbourhood spans more than this share of z is not used
  double inlier_m = 0.03;      ///< RANSAC: |T a - b| below this is an inlier [m]
  int ransac_iterations = 300;
  int min_inliers = 25;           ///< fewer: refused
  double min_inlier_share = 0.3;  ///< of the matches with depth at both ends
  double min_spread_m = 0.15;     ///< second principal standard deviation of the inliers [m]
  std::uint64_t seed = 1;         ///< RANSAC samples: seed ^ f(ref, cur), the same on every run
};

struct FeatureMotion {
  bool valid = false;
  std::string reason;  ///< why refused: a short key ("few inliers", ...) for the counts
  std::string status;  ///< the reason with its figures, or "ok"
  std::uint64_t ref_seq = 0, cur_seq = 0;
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();  ///< depth camera cur -> depth camera ref
  int matches = 0;                                              ///< matches of the pair
  int with_depth = 0;                                           ///< of them with depth at both ends
  int inliers = 0;                                              ///< RANSAC inliers after the refits
  double rms_m = 0;                                             ///< of the inliers' 3D residuals
  /// sum over inliers of J^T J, J = [-[p]x, I] (p = T a in the ref frame; rotation first,
  /// left perturbation of T_ref_cur), i.e. the information up to the point variance
  /// [1/rad^2, 1/m^2], the convention of the ICP information (RelativePose::information).
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
};

/// Refusals by reason and the figures of the accepted motions, for the run summary.
struct FeatureMotionCounts {
  int pairs = 0, accepted = 0;
  std::map<std::string, int> refused;
  /// Of the accepted motions whose two frames carry a ground-truth pose: the translation
  /// [m] and rotation [deg] errors against the true motion (a check on the method).
  std::vector<double> gt_translation_error_m, gt_rotation_error_deg;
  [[nodiscard]] std::string summary() const;
};

class FeatureMotionEstimator {
 public:
  explicit FeatureMotionEstimator(const FeatureMotionOptions& options = {});
  /// The motion of m.cur against m.ref (both with their source frames); invalid with the
  /// reason without a reference, frames, depth, or enough consistent pairs.
  FeatureMotion estimate(const Matches& m);
  [[nodiscard]] const FeatureMotionCounts& counts() const { return counts_; }

 private:
  [[nodiscard]] DepthLookupOptions depth_options() const {
    return {options_.min_depth_m, options_.max_depth_m, options_.max_rel_step};
  }
  FeatureMotion refuse(FeatureMotion r, const char* reason, const std::string& detail);
  FeatureMotionOptions options_;
  FeatureMotionCounts counts_;
  std::uint64_t ref_seq_ = ~std::uint64_t{0};  ///< the keyframe whose depth lookup is kept
  std::optional<ColourDepth> ref_depth_;
};

}  // namespace rgbdflow::colour
