// Global scale between SFM points (arbitrary scale) and metric depth points from
// random point-pair distance ratios and the iterative Pauta (3-sigma) rule:
// eqs. 3-5 of the enhanced-mapping method (section 3.4.2).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rgbdflow::mapping {

struct PautaOptions {
  int num_ratios = 8000;            ///< random point pairs drawn (eq. 3); fewer when fewer pairs exist
  std::uint64_t seed = 1;           ///< pair sampling is reproducible
  double sigma_factor = 3.0;        ///< Pauta rule: reject |S_i - median| > k * sigma (eq. 4)
  int max_iterations = 100;         ///< safety bound; the rule normally stops much earlier
  bool per_axis = false;            ///< eq. 5: one scale per axis instead of one isotropic scale
  double min_sfm_distance = 1e-9;   ///< pairs closer than this (SFM units, relative to the cloud
                                    ///< extent) carry no scale information and are skipped
  double max_relative_sigma = 0.1;  ///< failure when sigma / scale of the inliers exceeds this
  double min_inlier_share = 0.2;    ///< failure when fewer inliers than this share of the ratios remain
  /// Before the final Pauta pass, drop tie *points* whose ratios with random partners
  /// disagree with the first scale estimate (median deviation, itself filtered by the
  /// 3-sigma rule). With 30 % outlier points half of all pairs touch one, more than the
  /// ratio-level rule alone can absorb; the paper pairs Pauta with RANSAC for the same reason.
  bool reject_points = true;
  int partners_per_point = 31;  ///< partners drawn per point for its consistency score
};

/// The result of one ratio set (one axis, or the isotropic distance).
struct PautaSet {
  double scale = 1.0;   ///< mean of the inlier ratios
  double median = 0.0;  ///< median of the final inlier set
  double sigma = 0.0;   ///< RMS deviation of the inliers from their median
  int ratios = 0;       ///< ratios computed
  int inliers = 0;      ///< ratios surviving the rule
  int iterations = 0;   ///< rejection passes until no outlier remained
};

struct PautaResult {
  bool valid = false;
  std::string status;                                   ///< why not valid, or "ok"
  double scale = 1.0;                                   ///< isotropic scale: |Di - Dj| ≈ scale * |Si - Sj|
  Eigen::Vector3d scale_xyz = Eigen::Vector3d::Ones();  ///< per axis (eq. 5), when requested
  PautaSet isotropic;
  PautaSet axis[3];     ///< filled when per_axis
  int points_in = 0;    ///< tie points given
  int points_kept = 0;  ///< after the point-consistency rejection
};

/// Iterative Pauta rule on a set of values (eq. 4): repeatedly drops values farther than
/// k * sigma from the median (sigma = RMS deviation from the median) until none is dropped.
/// Returns the surviving values' statistics; `values` is consumed.
PautaSet pauta_filter(std::vector<double> values, double sigma_factor, int max_iterations);

/// Scale from point-pair distance ratios, eq. 3: ratio = |Di - Dj| / |Si - Sj|.
/// `sfm[i]` and `depth[i]` are the same physical point. With `groups`, both points of a
/// pair come from the same group: ratios are rigid-invariant, so the depth points of
/// each group (e.g. one keyframe pair, in its own camera frame) need no common frame.
PautaResult estimate_scale(const std::vector<Eigen::Vector3d>& sfm, const std::vector<Eigen::Vector3d>& depth,
                           const PautaOptions& options = {}, const std::vector<int>* groups = nullptr);

}  // namespace rgbdflow::mapping
