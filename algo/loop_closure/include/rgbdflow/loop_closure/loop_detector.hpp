// Loop closures between keyframes: a new keyframe's SIFT descriptors are matched
// against those of earlier keyframes (appearance score over their strongest keypoints,
// then Lowe's ratio test on the candidates' keypoints with depth), the matches verified
// in metric 3D (seeded 3-point RANSAC on both keyframes' back-projected depth, Horn /
// Besl-McKay closed form, eq. 6 of the enhanced-mapping method) and refined by projective
// point-to-plane ICP on the two depth images (depth_tracking::align_projective), which
// must agree with the RANSAC motion. A verified closure is a metric T_ref_cur between
// the depth cameras of the two keyframes with the ICP information.
//
//   LoopDetector loops(LoopOptions{});
//   for (each keyframe's Features f, with f.frame holding its RGB-D frame) {
//     const LoopResult r = loops.add(f);
//     if (r.found) // r.ref_seq, r.cur_seq, r.T_ref_cur, r.information, r.icp_inliers
//   }
//   loops.counts().summary();  // keyframes, candidates verified, refusals by reason, ms
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/depth_tracking/projective_icp.hpp"
#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/report.hpp"

namespace rgbdflow::colour {
class DescriptorIndex;
}

namespace rgbdflow::loop {

struct LoopOptions {
  // Candidates
  int min_gap_frames = 60;    ///< candidates are keyframes at least this many frames older [frames]
  int max_candidates = 3;     ///< verified per new keyframe, best appearance score first
  int score_keypoints = 150;  ///< strongest keypoints (response) of each keyframe kept for scoring
  int min_score = 15;         ///< ratio-test matches among those for a keyframe to be a candidate
  double ratio = 0.8;         ///< Lowe ratio: best < ratio * second best
  int kd_trees = 4;           ///< FLANN randomised kd-trees (seeded build) over the new keyframe
  int checks = 64;            ///< FLANN leaves visited per query
  // Metric verification (3D-3D)
  double min_depth_m = 0.2;  ///< keypoints with closer depth are not used
  double max_depth_m = 4.0;  ///< nor farther (Kinect depth noise grows with z^2)
  int min_matches = 30;      ///< ratio-test matches with depth in both keyframes
  int ransac_iterations = 1000;
  double inlier_m = 0.03;         ///< 3D distance of an inlier after the transform [m]
  int min_inliers = 25;           ///< RANSAC inliers
  double min_inlier_share = 0.3;  ///< RANSAC inliers / matches with depth
  double min_spread_m = 0.1;  ///< the inliers' second principal extent (1 sigma) [m]: not a line or a blob
  std::uint64_t seed = 1;     ///< RANSAC seed (mixed with the two keyframes' seqs)
  // ICP refinement on the two depth images at depth_scale
  double depth_scale = 0.5;           ///< keyframe depth kept at this resolution for the ICP
  double icp_min_inlier_share = 0.4;  ///< associations / valid source pixels at the finest level
  double icp_max_rms_m = 0.015;       ///< RMS point-to-plane residual of the inliers [m]
  /// ICP vs RANSAC motion. The sparse estimate is the start only: on Kinect v1 depth at
  /// 2-3 m its keypoint depth noise leaves it several cm / 2-3 deg off (kitchen-300).
  double max_correction_m = 0.10;   ///< translation [m]
  double max_correction_deg = 5.0;  ///< rotation [deg]
  /// The ICP motion must keep at least min_inliers of the matches within support_m: the
  /// appearance agrees with the dense alignment.
  double support_m = 0.06;
};

/// One candidate keyframe examined for a new keyframe.
struct LoopCandidate {
  std::uint64_t ref_seq = 0;
  int score = 0;    ///< ratio-test matches of its strongest keypoints
  int matches = 0;  ///< ratio-test matches with depth in both
  int ransac_inliers = 0;
  int icp_inliers = 0;
  double icp_inlier_share = 0, icp_rms_m = 0;
  double correction_m = 0, correction_deg = 0;  ///< ICP vs RANSAC
  int support = 0;                              ///< matches within support_m under the ICP motion
  Eigen::Isometry3d T_ransac = Eigen::Isometry3d::Identity();  ///< T_ref_cur of the RANSAC (when reached)
  Eigen::Isometry3d T_icp = Eigen::Isometry3d::Identity();     ///< T_ref_cur of the ICP (when reached)
  std::string refused;                                         ///< the reason ("" = verified)
  std::string reason;  ///< the refusal class ("few matches", "few inliers", ...), for counting
};

struct LoopResult {
  bool found = false;
  std::string status;  ///< "loop ref->cur, ..." or why none
  std::uint64_t ref_seq = 0, cur_seq = 0;
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();  ///< depth camera cur -> depth camera ref
  /// ICP J^T W J of T_ref_cur (rotation first, then translation, left perturbation in the
  /// ref frame; [1/rad^2, 1/m^2] up to the residual variance), summed over icp_inliers.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  int icp_inliers = 0;
  double icp_rms_m = 0;
  int ransac_inliers = 0;
  std::vector<LoopCandidate> candidates;  ///< verified ones, in order (the chosen one has refused "")
  int scored = 0;                         ///< earlier keyframes scored
  double cpu_ms = 0;                      ///< thread CPU time of this keyframe [ms]
};

/// What the detector did over the stream.
struct LoopCounts {
  int keyframes = 0;                        ///< keyframes added
  int keyframes_without_depth = 0;          ///< kept without depth: never a reference or a loop
  int without_candidate = 0;                ///< keyframes where no earlier keyframe scored >= min_score
  int verified = 0;                         ///< candidates verified
  int loops = 0;                            ///< closures found (one per keyframe at most)
  std::map<std::string, int> refused;       ///< refusal class -> candidates
  double cpu_ms_total = 0, cpu_ms_max = 0;  ///< per keyframe [ms]
  std::size_t stored_bytes = 0;             ///< descriptors, points and depth kept for earlier keyframes
  std::vector<std::string> events;          ///< one line per candidate verified: its figures and verdict
  [[nodiscard]] std::string summary() const;
};

/// The "loop_closure" report (JSON + Markdown): the counts, the refusals by reason and
/// one line per candidate verified.
Report loop_report(const LoopCounts& counts);

class LoopDetector {
 public:
  explicit LoopDetector(const LoopOptions& options);
  ~LoopDetector();
  LoopDetector(const LoopDetector&) = delete;
  LoopDetector& operator=(const LoopDetector&) = delete;

  /// A new keyframe (its SIFT features; `frame` with its depth): looks for a closure
  /// with the earlier keyframes, then keeps this one as a later reference.
  LoopResult add(const Features& keyframe);

  [[nodiscard]] const LoopCounts& counts() const { return counts_; }
  [[nodiscard]] const LoopOptions& options() const { return options_; }

  struct Keyframe;  ///< what is kept of an earlier keyframe (loop_detector.cpp)

 private:
  LoopCandidate verify(const Keyframe& ref, const Keyframe& cur, const colour::DescriptorIndex& cur_index,
                       const mapping::DepthPyramid& cur_pyramid, LoopResult* result) const;

  LoopOptions options_;
  mapping::IcpOptions icp_;
  std::vector<std::unique_ptr<Keyframe>> keyframes_;
  LoopCounts counts_;
};

}  // namespace rgbdflow::loop
