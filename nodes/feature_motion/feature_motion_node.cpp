// feature_motion: the metric motion of each frame against its colour keyframe from the
// matcher's keypoint pairs with depth at both ends (algo/sfm feature_motion.hpp: seeded
// 3-point RANSAC, Horn). One RelativePose per frame, in seq order (valid = false with the
// reason when refused or when there is nothing to estimate), so that the trajectory's
// streaming solves can wait for them. At end of stream: the report (pairs, accepted,
// refusals by reason). Threading: stateful (the keyframe's depth lookup), one instance.
//
//   features: { type: feature_motion, inputs: { matches: match.matches } }
#include <nlohmann/json.hpp>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/feature_motion.hpp"

namespace rgbdflow {

class FeatureMotionNode : public Node {
 public:
  static constexpr Input<Matches> kMatches{"matches", "matcher output: each frame against its keyframe"};
  static constexpr Output<RelativePose> kMotion{
      "motion", "metric T_ref_cur (depth cameras), ref = keyframe; one per frame (valid = false: refused)"};
  static constexpr Output<Report> kReport{"report", "at end of stream: pairs, accepted, refusals by reason"};

  static void describe(NodeSpec& s) {
    using O = colour::FeatureMotionOptions;
    s.doc("Metric frame-to-keyframe motion from matched keypoints with depth: seeded 3-point RANSAC, Horn.");
    s.input(kMatches).output(kMotion).output(kReport);
    const auto ranged = [&s](auto member, const char* name, const char* doc, double lo, double hi,
                             const char* unit = "") { s.param(member, name, doc).range(lo, hi).unit(unit); };
    ranged(&O::min_depth_m, "min_depth_m", "closer keypoint depth is not used", 0, 100, "m");
    ranged(&O::max_depth_m, "max_depth_m", "farther keypoint depth is not used", 0.1, 100, "m");
    ranged(&O::max_rel_step, "max_rel_step", "depth on a 3x3 step larger than this share of z is not used", 0,
           1);
    ranged(&O::inlier_m, "inlier_m", "3D inlier distance", 1e-4, 1, "m");
    ranged(&O::ransac_iterations, "ransac_iterations", "3-point RANSAC samples", 1, 1e7);
    ranged(&O::min_inliers, "min_inliers", "RANSAC inliers", 3, 1e5);
    ranged(&O::min_inlier_share, "min_inlier_share", "RANSAC inliers / matches with depth", 0, 1);
    ranged(&O::min_spread_m, "min_spread_m", "second principal extent of the inliers", 0, 10, "m");
    s.param(&O::seed, "seed", "RANSAC seed (mixed with the pair's seqs)");
  }

  explicit FeatureMotionNode(const NodeConfig& c) : motion_(c.params.bind<colour::FeatureMotionOptions>()) {}

  void process(Context& ctx) override {
    const auto m = ctx.get(kMatches);
    const colour::FeatureMotion r = motion_.estimate(*m);
    RelativePose rel;
    rel.ref_seq = r.valid ? r.ref_seq : m->cur_seq;
    rel.cur_seq = m->cur_seq;
    rel.valid = r.valid;
    rel.status = r.status;
    rel.T_ref_cur = r.T_ref_cur;
    rel.information = r.information;
    rel.inliers = r.inliers;
    rel.residual = r.rms_m;
    ctx.emit(kMotion, std::move(rel));
  }

  void flush(Context& ctx) override {
    const colour::FeatureMotionCounts& n = motion_.counts();
    nlohmann::json j;
    j["pairs"] = n.pairs;
    j["accepted"] = n.accepted;
    j["refused"] = n.refused;
    j["gt_translation_error_m"] = n.gt_translation_error_m;
    j["gt_rotation_error_deg"] = n.gt_rotation_error_deg;
    j["summary"] = n.summary();
    ctx.emit(kReport,
             Report{"feature_motion", j.dump(2) + "\n", "# Feature motion\n\n" + n.summary() + "\n"});
  }

 private:
  colour::FeatureMotionEstimator motion_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::FeatureMotionNode, "feature_motion")
