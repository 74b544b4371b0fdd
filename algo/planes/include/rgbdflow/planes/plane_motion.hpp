// Plane-to-plane odometry: the rigid motion between two frames from matched planes,
// with a fallback on 3-D point matches (e.g. SIFT keypoints lifted onto the planes)
// when the planes do not constrain all six degrees of freedom.
// A plane n . p + d = 0 of the current frame maps into the reference frame under
// p_ref = R p_cur + t as
//   n_ref = R n_cur,   d_ref = d_cur - n_ref . t.
// Rotation: maximise sum_i w_i n_ref_i . (R n_cur_i) (Kabsch / SVD of
// H = sum_i w_i n_cur_i n_ref_i^T; two non-parallel normals suffice).
// Translation: each match says that the centroid of either plane lies on the other
// (n_ref . (R c_cur + t) + d_ref = 0 and (R n_cur) . (c_ref - t) + d_cur = 0), weighted
// least squares; three planes with independent normals make it exact. Written at the
// centroids rather than at the camera origin, a small normal error of a far plane
// costs (error x centroid shift) instead of (error x distance to the camera).
// Matches whose own angle or offset residual exceeds the thresholds are dropped one
// at a time (worst first) and the motion re-solved.
// Fewer than three independent normals (conditioning below min_conditioning):
//   - 2 directions + point matches: R from the normals, the translation within the
//     span of the normals from the planes, the remaining component along
//     u = n_1 x n_2 from the points (1-point RANSAC on u . (p_ref - R p_cur), mean of
//     the inliers);
//   - fewer than 2 directions + point matches: R, t from the points alone (3-point
//     RANSAC, Umeyama / SVD least squares on the inliers);
//   - no points: the constant-velocity prior (prior_weight > 0) or rejection.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::planes {

struct PlaneObservation {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit
  double d = 0;                                       ///< [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double weight = 1;  ///< e.g. flatness
};

/// One 3-D point correspondence, each point in its own frame's depth-camera frame [m].
struct PointMatch {
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d cur = Eigen::Vector3d::Zero();
};

struct MotionOptions {
  double match_angle_deg = 8.0;              ///< normal angle of a match after the prior motion [deg]
  double match_offset_m = 0.08;              ///< |d| difference of a match after the prior motion [m]
  double min_conditioning = 0.15;            ///< smallest singular value of the unit normals, / sqrt(count)
  double max_rotation_residual_deg = 1.5;    ///< weighted RMS normal misalignment [deg]
  double max_translation_residual_m = 0.02;  ///< weighted RMS plane offset residual [m]
  /// > 0: when the matched normals span only a plane (2 independent directions), the
  /// unobserved translation comes from the prior: minimise sum w (n.t - dd)^2 +
  /// prior_weight * sum(w) |t - t_prior|^2. 0: such frames are rejected.
  double prior_weight = 0.01;
  bool prune_matches = true;      ///< drop matches with residuals above the thresholds, worst first
  double point_inlier_m = 0.015;  ///< point fallback: RANSAC inlier distance |p_ref - (R p_cur + t)| [m]
  int min_point_inliers = 8;      ///< point fallback: fewer inliers reject the frame
  double min_point_inlier_share = 0.3;  ///< ... or a smaller share of the point matches
  int point_ransac_iterations = 200;  ///< 3-point hypotheses (points only); the 1-D search tries every point
  std::uint64_t seed = 1;             ///< RANSAC sampling
};

struct MotionResult {
  bool valid = false;
  std::string status;  ///< why not valid
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();
  std::vector<std::pair<int, int>> matches;  ///< (ref index, cur index)
  double rotation_residual_deg = 0;
  double translation_residual_m = 0;
  double conditioning = 0;
  bool used_prior = false;  ///< translation partly from the prior (normals span only 2-D)
  /// Point fallback: 0 none, 1 one translation axis from the points, 6 full motion from the points.
  int point_dof = 0;
  int point_inliers = 0;  ///< point matches consistent with the motion (fallback only)
};

/// Mutual-best matches within the thresholds after applying the prior motion.
std::vector<std::pair<int, int>> match_planes(const std::vector<PlaneObservation>& ref,
                                              const std::vector<PlaneObservation>& cur,
                                              const Eigen::Isometry3d& T_ref_cur_prior,
                                              const MotionOptions& o);

/// Motion from given matches; `prior` is used only with MotionOptions::prior_weight > 0
/// and no usable `points`; `points` only when the normals do not span 3-D.
MotionResult motion_from_planes(const std::vector<PlaneObservation>& ref,
                                const std::vector<PlaneObservation>& cur,
                                const std::vector<std::pair<int, int>>& matches, const MotionOptions& o,
                                const Eigen::Isometry3d* prior = nullptr,
                                const std::vector<PointMatch>* points = nullptr);

/// match_planes, then motion_from_planes.
MotionResult estimate_plane_motion(const std::vector<PlaneObservation>& ref,
                                   const std::vector<PlaneObservation>& cur,
                                   const Eigen::Isometry3d& T_ref_cur_prior, const MotionOptions& o,
                                   const std::vector<PointMatch>* points = nullptr);

/// The tracking policy of PlaneOdometry.
struct OdometryOptions {
  bool constant_velocity = true;  ///< the previous motion is the matching prior (else: no motion)
  /// The reference is replaced after this many tracked frames (1: every frame, frame to
  /// frame), or earlier when fewer than 4 planes matched.
  int keyframe_every = 5;
  /// After this many consecutive rejected frames the current frame becomes the
  /// reference at its predicted pose (re-initialisation; its pose stays invalid).
  int max_lost = 3;
};

/// Frame-to-reference plane odometry. The reference is the last accepted frame; a
/// rejected or skipped frame keeps it, and its pose is the constant-velocity
/// prediction, marked invalid.
class PlaneOdometry {
 public:
  struct Step {
    bool valid = false;
    std::string status;
    Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
    MotionResult motion;  ///< against the reference frame
  };

  explicit PlaneOdometry(const MotionOptions& options = {}, const OdometryOptions& policy = {})
      : o_(options), policy_(policy) {}
  /// Tracks one frame; `skip` (e.g. a gated frame) only predicts. `points`: optional
  /// point matches between the current reference frame and this frame (fallback).
  Step track(const std::vector<PlaneObservation>& planes, bool skip = false,
             const std::vector<PointMatch>* points = nullptr);
  /// True when the last tracked frame became the new reference.
  [[nodiscard]] bool reference_changed() const { return have_ref_ && frames_since_ref_ == 0; }

 private:
  MotionOptions o_;
  OdometryOptions policy_;
  int lost_ = 0;
  bool have_ref_ = false;
  Eigen::Isometry3d T_ref_last_ = Eigen::Isometry3d::Identity();  ///< last tracked frame, in the reference
  std::vector<PlaneObservation> ref_;
  Eigen::Isometry3d T_world_ref_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  ///< per frame: T_prev_cur
  int frames_since_ref_ = 0;
};

}  // namespace rgbdflow::planes
