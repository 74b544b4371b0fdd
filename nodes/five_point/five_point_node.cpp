// five_point: relative motion of the colour camera between two keyframes, up to scale
// (section 3.3 of the enhanced-mapping method): Nister's five-point essential matrix in
// USAC RANSAC, pose recovery, LM refinement (Ceres), after depth-aided rejection of the
// matches that contradict the optional metric `prior` (ICP, chained to the keyframe).
// One pose per frame (invalid with the reason for non-keyframes). Threading: one instance.
//
//   motion: { type: five_point, inputs: { matches: match.matches, prior: icp.pose } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/keyframe_motion.hpp"

namespace rgbdflow {

class FivePointNode : public Node {
 public:
  static constexpr Input<Matches> kMatches{"matches", "matches against the keyframe"};
  static constexpr Input<RelativePose> kPrior{"prior", "metric ICP motion of the depth camera", true};
  static constexpr Output<RelativePose> kPose{"pose", "colour-camera T_ref_cur, unit translation"};
  static constexpr Output<Matches> kInliers{"inliers", "the inlier matches of the pose"};

  static void describe(NodeSpec& s) {
    using F = colour::FivePointOptions;
    using colour::RobustMethod;
    s.doc("Five-point essential matrix (USAC), pose recovery, depth-aided rejection, LM refinement.");
    s.input(kMatches).input(kPrior).output(kPose).output(kInliers);
    s.param(&F::method, "method",
            {{"usac_accurate", RobustMethod::kUsacAccurate},
             {"usac_magsac", RobustMethod::kUsacMagsac},
             {"ransac", RobustMethod::kRansac}},
            "robust estimator");
    s.param(&F::threshold_px, "threshold_px", "RANSAC inlier threshold").range(0.05, 50).unit("px");
    s.param(&F::confidence, "confidence", "RANSAC confidence").range(0.5, 0.999999);
    s.param(&F::max_iterations, "max_iterations", "RANSAC iterations cap").range(10, 1000000);
    s.param(&F::min_inliers, "min_inliers", "fewer inliers: invalid").min(5);
    s.param(&F::min_parallax_px, "min_parallax_px", "median parallax after rotation below this: degenerate")
        .min(0)
        .unit("px");
    s.param(&F::refine, "refine", "Levenberg-Marquardt refinement over the inliers (Ceres)");
    s.param(&F::refine_inlier_px, "refine_inlier_px", "inlier re-selection threshold after LM")
        .range(0.05, 50)
        .unit("px");
    s.param(&colour::KeyframeMotionOptions::prior_threshold_px, "prior_threshold_px",
            "depth-aided rejection threshold; 0 = off")
        .min(0)
        .unit("px");
    s.param(&colour::DepthLookupOptions::max_depth_m, "depth_max_m", "farther depth is not used")
        .range(0.1, 100)
        .unit("m");
  }

  explicit FivePointNode(const NodeConfig& c)
      : five_point_(c.params.bind<colour::FivePointOptions>()),
        motion_(c.params.bind<colour::KeyframeMotionOptions>()),
        depth_(c.params.bind<colour::DepthLookupOptions>()) {}

  void process(Context& ctx) override {
    const auto m = ctx.get(kMatches);
    const auto prior = priors_.add(*m, ctx.get(kPrior).get());
    colour::KeyframeMotion r = colour::estimate_keyframe_motion(*m, prior, five_point_, motion_, depth_);
    ctx.emit(kPose, std::move(r.pose));
    ctx.emit(kInliers, std::make_shared<const Matches>(std::move(r.inliers)));
  }

 private:
  colour::FivePointOptions five_point_;
  colour::KeyframeMotionOptions motion_;
  colour::DepthLookupOptions depth_;
  colour::PriorChain priors_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::FivePointNode, "five_point")
