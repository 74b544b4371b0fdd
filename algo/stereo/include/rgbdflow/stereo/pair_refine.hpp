// The relative pose of a stereo pair refined from the two images before the sweep.
//
// A plane sweep takes the pair's relative pose as exact: an error of a tenth of a
// degree between two keyframes 1.5 m apart moves the epipolar geometry by a pixel and
// the depth at 5 m by centimetres, and the poses of a pose graph, however well placed
// globally, are not that precise between two keyframes (on the synthetic corridor the
// final poses' paired keyframes are 0.09 deg apart from the true relative rotation on
// average: docs/benchmarks/stereo.md). So, as PMVS works on bundle-adjusted cameras,
// each pair is refined from its own images first:
//   1. SIFT keypoints of both colour images (PairRefiner keeps them per keyframe id),
//      FLANN matching with Lowe's ratio and a mutual check (algo/features);
//   2. matches within gate_px (Sampson distance) of the given relative pose's epipolar
//      geometry;
//   3. Levenberg-Marquardt of the rotation and the translation direction over them
//      (Sampson error, Huber; rgbdflow::colour::refine_relative_pose, algo/sfm), inliers
//      re-selected within inlier_px, `rounds` times;
//   4. the baseline length stays the given poses' (the metric scale), the reference
//      keyframe stays where it is: only the partner moves, T_world_src = T_world_ref ·
//      T_src_ref⁻¹.
// A refinement is applied only when it fits the matches better than the given poses:
// the median Sampson error of the gated matches must drop (a robust statistic the LM
// does not minimise; with poses that are already right, SIFT's localisation errors can
// pull the LM into a wrong minimum of a near-planar scene, which this catches). One that
// finds fewer than min_inliers, or moves the rotation by more than max_rotation_deg or
// the translation direction by more than max_direction_deg, is not applied either; the
// result says why, and the caller decides (dense_stereo warns, naming the pair).
#pragma once

#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/core/types.hpp>

#include "rgbdflow/stereo/plane_sweep.hpp"

namespace rgbdflow::stereo {

/// What dense_stereo does with a pair whose refinement is not applied.
enum class RefineFallback {
  kGivenPoses,  ///< sweep at the given poses (counted and warned)
  kRefuse,      ///< refuse the pair (warned)
};

struct PairRefineOptions {
  bool enabled = true;  ///< false: sweep at the given poses
  RefineFallback fallback = RefineFallback::kGivenPoses;
  int n_features = 1000;  ///< SIFT keypoints per image at most (the strongest of given ones)
  // Detection when no features are given (add_features): OpenCV's SIFT on the image at half size.
  int first_octave = -1;            ///< SIFT's first octave (SiftOptions::first_octave)
  double image_scale = 0.5;         ///< SIFT detects on the image resized by this (SiftOptions::image_scale)
  double gate_px = 6.0;             ///< matches this close to the given epipolar geometry [px]
  double inlier_px = 1.5;           ///< inliers after each LM round [px]
  int rounds = 3;                   ///< LM -> re-select -> LM ...
  int min_inliers = 40;             ///< fewer: not refined
  double max_rotation_deg = 1.0;    ///< a larger change of the relative rotation: not refined
  double max_direction_deg = 10.0;  ///< a larger change of the baseline direction: not refined
};

struct PairRefineResult {
  bool refined = false;
  std::string status;  ///< "" when refined, else why not
  /// The partner's pose: refined, or as given when not refined.
  Eigen::Isometry3d T_world_src = Eigen::Isometry3d::Identity();
  int matches = 0;                  ///< after the ratio and mutual checks
  int candidates = 0;               ///< within gate_px of the given poses
  int inliers = 0;                  ///< within inlier_px after the last round
  double residual_px = 0;           ///< RMS Sampson error of the inliers after the refinement
  double given_median_px = 0;       ///< median Sampson error of the gated matches at the given poses
  double refined_median_px = 0;     ///< ... at the refined poses
  double rotation_change_deg = 0;   ///< refined vs given relative rotation
  double direction_change_deg = 0;  ///< refined vs given baseline direction
  double cpu_ms = 0;                ///< thread CPU time of the call (detection included) [ms]
};

/// Holds the SIFT detector and the features of the last keyframes it saw (by id), so a
/// keyframe matched first as the reference and later as the partner is detected once.
class PairRefiner {
 public:
  explicit PairRefiner(const PairRefineOptions& options, std::size_t cached_keyframes = 32);
  ~PairRefiner();
  PairRefiner(const PairRefiner&) = delete;
  PairRefiner& operator=(const PairRefiner&) = delete;

  /// Features of keyframe `id` detected elsewhere (e.g. the graph's SIFT node, in pixels
  /// of `camera`): used instead of detecting again; the n_features strongest are kept.
  void add_features(std::uint64_t id, const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& descriptors,
                    const PinholeCamera& camera);

  [[nodiscard]] bool has_features(std::uint64_t id) const {
    for (const auto& [k, f] : cache_)
      if (k == id) return true;
    return false;
  }

  /// Refines src's pose relative to ref (both colour views with their given poses).
  PairRefineResult refine(std::uint64_t ref_id, const View& ref, std::uint64_t src_id, const View& src);

  [[nodiscard]] const PairRefineOptions& options() const { return options_; }

 private:
  struct Features;
  std::shared_ptr<const Features> cached(std::uint64_t id);
  std::shared_ptr<const Features> keep(
      std::uint64_t id, const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& descriptors,
      const PinholeCamera& camera);  ///< moved to the front; nullptr if not kept

  PairRefineOptions options_;
  std::size_t cached_;
  struct Detector;
  std::unique_ptr<Detector> detector_;
  std::list<std::pair<std::uint64_t, std::shared_ptr<const Features>>> cache_;  ///< most recent first
};

/// One keyframe pair as dense_stereo handles it: refined (when options().enabled), then
/// swept at the refined poses, or at the given ones, or refused, by options().fallback.
struct PairOutcome {
  SweepResult sweep;        ///< sweep.ok: the depth map of ref
  PairRefineResult refine;  ///< refine.refined: swept at refine.T_world_src
  /// "" or the warning: "keyframe <ref> with <src>: refused, ..." or "...: swept at the
  /// given poses, not refined: <why>".
  std::string warning;
};
PairOutcome refine_and_sweep(PairRefiner& refiner, const SweepOptions& sweep, std::uint64_t ref_id,
                             const View& ref, std::uint64_t src_id, View src);

}  // namespace rgbdflow::stereo
