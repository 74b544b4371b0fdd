// Relative camera motion up to scale from point correspondences (section 3.3 of the
// enhanced-mapping method): Nistér's five-point essential matrix inside (USAC) RANSAC,
// cheirality-checked pose recovery, Levenberg-Marquardt refinement of R and the unit t
// over the inliers (Sampson error, Ceres), degeneracy checks, and the depth-aided
// rejection of matches that contradict a metric prior (ICP) before RANSAC.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace rgbdflow::colour {

enum class RobustMethod { kUsacAccurate, kUsacMagsac, kRansac };

struct FivePointOptions {
  RobustMethod method = RobustMethod::kUsacAccurate;
  double threshold_px = 1.0;      ///< RANSAC inlier threshold (epipolar distance) [px]
  double confidence = 0.999;      ///< RANSAC confidence
  int max_iterations = 1000;      ///< RANSAC iterations cap
  int min_inliers = 15;           ///< fewer inliers: invalid result
  double min_parallax_px = 1.0;   ///< median rotation-compensated parallax below this: pure rotation
  double distance_thresh = 1e4;   ///< recoverPose: farther points [baselines] count as at infinity
  bool refine = true;             ///< LM refinement with Ceres
  int refine_iterations = 50;     ///< LM iterations cap
  double refine_huber_px = 1.0;   ///< upper bound of the Huber scale (2 sigma of the inliers) [px]
  double refine_inlier_px = 2.0;  ///< after LM, inliers are re-selected within 3 sigma, at most this [px]
  int refine_rounds = 4;          ///< LM -> re-select inliers -> LM ... (stops when the set is stable)
};

struct FivePointResult {
  bool valid = false;
  std::string status;                                           ///< "" when valid, else why not
  Eigen::Matrix3d R_cur_ref = Eigen::Matrix3d::Identity();      ///< X_cur = R X_ref + t
  Eigen::Vector3d t_cur_ref = Eigen::Vector3d::Zero();          ///< unit
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();  ///< inverse; unit translation
  std::vector<std::uint8_t> inlier_mask;                        ///< per input correspondence
  int inliers = 0;
  double residual_px = 0;         ///< RMS Sampson error over the inliers [px]
  double median_parallax_px = 0;  ///< rotation-compensated, over the inliers
  bool refined = false;
  int refine_iterations = 0;
  double ransac_ms = 0;  ///< time in findEssentialMat + recoverPose
  double refine_ms = 0;  ///< time in the LM refinement
};

/// ref_px[i] <-> cur_px[i] in pixels of one pinhole camera K (the colour camera).
FivePointResult estimate_five_point(const std::vector<cv::Point2d>& ref_px,
                                    const std::vector<cv::Point2d>& cur_px, const Eigen::Matrix3d& K,
                                    const FivePointOptions& options);

struct RefineResult {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::UnitZ();
  int iterations = 0;
  bool converged = false;
  double initial_cost = 0, final_cost = 0;
};

/// LM over (R, t) with t on the unit sphere, minimising the Sampson error of
/// x_cur^T [t]x R x_ref (normalised coordinates, scaled to px by `focal_px`).
RefineResult refine_relative_pose(const std::vector<Eigen::Vector3d>& ref_normalised,
                                  const std::vector<Eigen::Vector3d>& cur_normalised,
                                  const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0, double focal_px,
                                  double huber_px, int max_iterations);

/// Sampson distance [px] of one correspondence under E = [t]x R (normalised coords).
double sampson_px(const Eigen::Matrix3d& E, const Eigen::Vector3d& x_ref, const Eigen::Vector3d& x_cur,
                  double focal_px);

struct PriorRejection {
  std::vector<std::uint8_t> keep;  ///< per correspondence
  int checked = 0;                 ///< correspondences with a depth point
  int rejected = 0;
};

/// Depth-aided outlier rejection: X_ref[i] (metric, ref colour frame; empty when no
/// depth) is moved by the metric prior T_cur_ref and projected with K; the match is
/// rejected when that lands farther than threshold_px from cur_px[i]. Matches without
/// depth are kept.
PriorRejection reject_by_prior(const std::vector<std::optional<Eigen::Vector3d>>& X_ref,
                               const std::vector<cv::Point2d>& cur_px, const Eigen::Isometry3d& T_cur_ref,
                               const Eigen::Matrix3d& K, double threshold_px);

}  // namespace rgbdflow::colour
