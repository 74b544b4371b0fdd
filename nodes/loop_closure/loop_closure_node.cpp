// loop_closure: loop closures between the matcher's keyframes for the keyframe pose graph
// (algo/loop_closure): earlier keyframes (at least min_gap_frames older) that look alike
// are verified in metric 3D (seeded RANSAC on both depths, then projective ICP that must
// agree). One RelativePose per frame, in seq order (valid = false with the reason when
// there is no closure), so that the trajectory's streaming solves can wait for them. At
// end of stream: the report (keyframes, candidates, loops, refusals by reason, CPU time).
// Threading: stateful (the earlier keyframes), one instance.
//
//   loops: { type: loop_closure, inputs: { matches: match.matches } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/loop_closure/loop_detector.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class LoopClosureNode : public Node {
 public:
  static constexpr Input<Matches> kMatches{"matches", "matcher output; its keyframes are searched"};
  static constexpr Output<RelativePose> kLoop{
      "loop",
      "metric T_ref_cur, ref = earlier keyframe, ICP information; one per frame (valid = false: none)"};
  static constexpr Output<Report> kReport{"report",
                                          "at end of stream: candidates, loops, refusals by reason"};

  static void describe(NodeSpec& s) {
    using O = loop::LoopOptions;
    s.doc("Loop closures between keyframes: SIFT candidates, metric RANSAC on depth, ICP verification.");
    s.input(kMatches).output(kLoop).output(kReport);
    const auto ranged = [&s](auto member, const char* name, const char* doc, double lo, double hi,
                             const char* unit = "") { s.param(member, name, doc).range(lo, hi).unit(unit); };
    ranged(&O::min_gap_frames, "min_gap_frames", "candidates are at least this much older", 1, 1e9, "frames");
    ranged(&O::max_candidates, "max_candidates", "verified per keyframe, best score first", 1, 100);
    ranged(&O::score_keypoints, "score_keypoints", "strongest keypoints per keyframe for the score", 1, 1e5);
    ranged(&O::min_score, "min_score", "ratio-test matches of those for a candidate", 0, 1e5);
    ranged(&O::ratio, "ratio", "Lowe ratio: best < ratio * second best", 0.1, 1);
    ranged(&O::kd_trees, "kd_trees", "FLANN randomised kd-trees (seeded build)", 1, 32);
    ranged(&O::checks, "checks", "FLANN leaves visited per query", 1, 4096);
    ranged(&O::min_depth_m, "min_depth_m", "closer keypoint depth is not used", 0, 100, "m");
    ranged(&O::max_depth_m, "max_depth_m", "farther keypoint depth is not used", 0.1, 100, "m");
    ranged(&O::min_matches, "min_matches", "ratio-test matches with depth in both", 3, 1e5);
    ranged(&O::ransac_iterations, "ransac_iterations", "3-point RANSAC samples", 1, 1e7);
    ranged(&O::inlier_m, "inlier_m", "3D inlier distance", 1e-4, 1, "m");
    ranged(&O::min_inliers, "min_inliers", "RANSAC inliers", 3, 1e5);
    ranged(&O::min_inlier_share, "min_inlier_share", "RANSAC inliers / matches", 0, 1);
    ranged(&O::min_spread_m, "min_spread_m", "second principal extent of the inliers", 0, 10, "m");
    s.param(&O::seed, "seed", "RANSAC seed (mixed with the two keyframes' seqs)");
    ranged(&O::depth_scale, "depth_scale", "keyframe depth kept at this resolution for the ICP", 0.05, 1);
    ranged(&O::icp_min_inlier_share, "icp_min_inlier_share", "ICP associations / valid pixels", 0, 1);
    ranged(&O::icp_max_rms_m, "icp_max_rms_m", "ICP point-to-plane RMS", 1e-4, 1, "m");
    ranged(&O::max_correction_m, "max_correction_m", "ICP vs RANSAC translation", 1e-4, 10, "m");
    ranged(&O::max_correction_deg, "max_correction_deg", "ICP vs RANSAC rotation", 1e-3, 180, "deg");
    ranged(&O::support_m, "support_m", "min_inliers matches must be this close under the ICP motion", 1e-4, 1,
           "m");
  }

  explicit LoopClosureNode(const NodeConfig& c) : loops_(c.params.bind<loop::LoopOptions>()) {}

  void process(Context& ctx) override {
    const auto m = ctx.get(kMatches);
    RelativePose rel;
    rel.ref_seq = rel.cur_seq = m->cur_seq;
    rel.valid = false;
    rel.status = "not a keyframe";
    if (m->keyframe && m->cur) {
      const loop::LoopResult r = loops_.add(*m->cur);
      rel.status = r.status;
      if (r.found) {
        rel.valid = true;
        rel.ref_seq = r.ref_seq;
        rel.T_ref_cur = r.T_ref_cur;
        rel.information = r.information;
        rel.inliers = r.icp_inliers;
        rel.residual = r.icp_rms_m;
      }
    }
    ctx.emit(kLoop, std::move(rel));
  }

  void flush(Context& ctx) override {
    const loop::LoopCounts& n = loops_.counts();
    if (n.keyframes_without_depth > 0)
      ctx.warn(std::to_string(n.keyframes_without_depth) + " keyframes without depth: never part of a loop");
    ctx.emit(kReport, loop::loop_report(n));
  }

 private:
  loop::LoopDetector loops_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::LoopClosureNode, "loop_closure")
