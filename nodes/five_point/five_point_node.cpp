// five_point: relative motion of the colour camera between two keyframes, up to scale
// (section 3.3 of the enhanced-mapping method): Nistér's five-point essential matrix
// in USAC RANSAC, cheirality-checked pose recovery, LM refinement of R and the unit t
// over the inliers (Ceres, Sampson error). Depth-aided outlier rejection: with the
// optional metric `prior` (ICP, depth-camera frame) and the keyframe's depth, a match
// whose ref depth point (eq. 1), moved by the prior and projected into cur, lands more
// than prior_threshold_px away is removed before RANSAC.
//
// Inputs:  matches   Matches       from matcher (one per frame)
//          prior     RelativePose  optional, metric T_ref_cur of the depth camera (ICP);
//                                  per frame (ref = previous frame, chained here up to the
//                                  keyframe) or against the keyframe directly
// Outputs: pose      RelativePose  per frame: T_ref_cur of the COLOUR camera, up_to_scale,
//                                  unit translation, inliers, residual = RMS Sampson [px];
//                                  valid=false + status for non-keyframes ("not a
//                                  keyframe"), the first frame and degenerate input
//          inliers   Matches       the inlier matches (empty and valid=false when no pose)
// Params:  method             string "usac_accurate"  | "usac_magsac" | "ransac"
//          threshold_px       double 1.0   RANSAC inlier threshold [px]
//          confidence         double 0.999
//          max_iterations     int    1000
//          min_inliers        int    15
//          min_parallax_px    double 1.0   median rotation-compensated parallax; below: degenerate
//          refine             bool   true  LM refinement (Ceres)
//          refine_inlier_px   double 2.0   inlier re-selection threshold after LM [px]
//          prior_threshold_px double 8.0   depth-aided rejection threshold [px]; 0 = off
//          depth_max_m        double 10.0  farther depth is not used [m]
// Threading: stateful (chains per-frame priors to the keyframe): one instance.
//
//   motion:
//     type: five_point
//     inputs: { matches: match.matches, prior: icp.pose }
//     params: { method: usac_accurate, threshold_px: 1.0 }
#include <memory>
#include <optional>

#include "colour_adapters.hpp"
#include "five_point.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class FivePointNode : public Node {
 public:
  static constexpr Input<Matches> kMatches{"matches", "matches against the keyframe"};
  static constexpr Input<RelativePose> kPrior{"prior", "metric ICP motion of the depth camera", true};
  static constexpr Output<RelativePose> kPose{"pose", "colour-camera T_ref_cur, unit translation"};
  static constexpr Output<Matches> kInliers{"inliers", "the inlier matches of the pose"};

  static void describe(NodeSpec& s) {
    s.doc("Five-point essential matrix (USAC), pose recovery, depth-aided rejection, LM refinement.");
    s.input(kMatches).input(kPrior).output(kPose).output(kInliers);
    s.param("method", "usac_accurate", "robust estimator")
        .choices({"usac_accurate", "usac_magsac", "ransac"});
    s.param("threshold_px", 1.0, "RANSAC inlier threshold").range(0.05, 50).unit("px");
    s.param("confidence", 0.999, "RANSAC confidence").range(0.5, 0.999999);
    s.param("max_iterations", 1000, "RANSAC iterations cap").range(10, 1000000);
    s.param("min_inliers", 15, "fewer inliers: invalid").min(5);
    s.param("min_parallax_px", 1.0, "median parallax after rotation below this: degenerate")
        .min(0)
        .unit("px");
    s.param("refine", true, "Levenberg-Marquardt refinement over the inliers (Ceres)");
    s.param("refine_inlier_px", 2.0, "inlier re-selection threshold after LM").range(0.05, 50).unit("px");
    s.param("prior_threshold_px", 8.0, "depth-aided rejection threshold; 0 = off").min(0).unit("px");
    s.param("depth_max_m", 10.0, "farther depth is not used").range(0.1, 100).unit("m");
  }

  explicit FivePointNode(const NodeConfig& c) {
    const Params& p = c.params;
    const std::string m = p.get<std::string>("method");
    opt_.method = m == "usac_magsac" ? colour::RobustMethod::kUsacMagsac
                  : m == "ransac"    ? colour::RobustMethod::kRansac
                                     : colour::RobustMethod::kUsacAccurate;
    opt_.threshold_px = p.get<double>("threshold_px");
    opt_.confidence = p.get<double>("confidence");
    opt_.max_iterations = p.get<int>("max_iterations");
    opt_.min_inliers = p.get<int>("min_inliers");
    opt_.min_parallax_px = p.get<double>("min_parallax_px");
    opt_.refine = p.get<bool>("refine");
    opt_.refine_inlier_px = p.get<double>("refine_inlier_px");
    prior_threshold_px_ = p.get<double>("prior_threshold_px");
    depth_.max_depth_m = p.get<double>("depth_max_m");
  }

  void process(Context& ctx) override {
    const auto m = ctx.get(kMatches);
    const std::optional<Eigen::Isometry3d> prior = chain_prior(*m, ctx.get(kPrior).get());
    RelativePose pose;
    pose.ref_seq = m->ref_seq;
    pose.cur_seq = m->cur_seq;
    pose.up_to_scale = true;
    pose.valid = false;
    auto inliers = std::make_shared<Matches>();  // the header fields of m, without copying its matches
    inliers->ref_seq = m->ref_seq;
    inliers->cur_seq = m->cur_seq;
    inliers->ref = m->ref;
    inliers->cur = m->cur;
    inliers->keyframe = m->keyframe;
    inliers->candidates = m->candidates;
    inliers->after_ratio = m->after_ratio;
    inliers->after_mutual = m->after_mutual;
    inliers->tracked_share = m->tracked_share;
    inliers->valid = false;
    if (!m->valid) {
      pose.status = m->status;
    } else if (!m->keyframe) {
      pose.status = "not a keyframe";
    } else {
      estimate(*m, prior, pose, *inliers);
    }
    if (!inliers->valid) inliers->status = pose.status;
    ctx.emit(kPose, std::move(pose));
    ctx.emit(kInliers, std::shared_ptr<const Matches>(std::move(inliers)));
  }

 private:
  void estimate(const Matches& m, const std::optional<Eigen::Isometry3d>& prior_depth, RelativePose& pose,
                Matches& inliers) const {
    std::vector<cv::Point2d> ref_px, cur_px;
    colour::matched_pixels(m, ref_px, cur_px);
    const Eigen::Matrix3d K = m.cur->camera.K();
    // Depth-aided rejection before RANSAC.
    std::vector<int> kept(ref_px.size());
    for (std::size_t i = 0; i < kept.size(); ++i) kept[i] = static_cast<int>(i);
    std::string note;
    const RgbdFrame* ref_frame = m.ref->frame.get();
    if (prior_depth && prior_threshold_px_ > 0 && ref_frame != nullptr) {
      if (auto depth = colour::colour_depth(ref_frame, depth_)) {
        const Eigen::Isometry3d& T_cd = ref_frame->T_color_depth;
        const Eigen::Isometry3d T_cur_ref = (T_cd * *prior_depth * T_cd.inverse()).inverse();
        std::vector<std::optional<Eigen::Vector3d>> X(ref_px.size());
        for (std::size_t i = 0; i < X.size(); ++i) X[i] = depth->point_colour(ref_px[i].x, ref_px[i].y);
        const auto rej = colour::reject_by_prior(X, cur_px, T_cur_ref, K, prior_threshold_px_);
        std::vector<cv::Point2d> r2, c2;
        kept.clear();
        for (std::size_t i = 0; i < X.size(); ++i) {
          if (!rej.keep[i]) continue;
          kept.push_back(static_cast<int>(i));
          r2.push_back(ref_px[i]);
          c2.push_back(cur_px[i]);
        }
        ref_px.swap(r2);
        cur_px.swap(c2);
        note = "; prior rejected " + std::to_string(rej.rejected) + " of " + std::to_string(rej.checked);
      }
    }
    const colour::FivePointResult r = colour::estimate_five_point(ref_px, cur_px, K, opt_);
    pose.T_ref_cur = r.T_ref_cur;
    pose.inliers = r.inliers;
    pose.residual = r.residual_px;
    pose.valid = r.valid;
    pose.status = r.status + note;
    if (!r.valid) return;
    for (std::size_t k = 0; k < kept.size(); ++k)
      if (r.inlier_mask[k]) inliers.matches.push_back(m.matches[static_cast<std::size_t>(kept[k])]);
    inliers.valid = true;
  }

  /// The metric prior T_ref_cur (depth camera) from the keyframe to this frame, chaining
  /// per-frame ICP motions; nullopt when it cannot be formed.
  std::optional<Eigen::Isometry3d> chain_prior(const Matches& m, const RelativePose* p) {
    std::optional<Eigen::Isometry3d> T;
    if (p != nullptr && p->valid && !p->up_to_scale) {
      if (p->ref_seq == m.ref_seq && p->cur_seq == m.cur_seq) {
        T = p->T_ref_cur;
      } else if (chain_ok_ && chain_ref_seq_ == m.ref_seq && p->ref_seq == chain_last_seq_ &&
                 p->cur_seq == m.cur_seq) {
        T = T_chain_ * p->T_ref_cur;
      }
    }
    chain_ok_ = T.has_value();
    if (T) {
      T_chain_ = *T;
      chain_ref_seq_ = m.ref_seq;
      chain_last_seq_ = m.cur_seq;
    }
    if (m.keyframe) {  // the chain restarts at the new keyframe
      T_chain_ = Eigen::Isometry3d::Identity();
      chain_ref_seq_ = chain_last_seq_ = m.cur_seq;
      chain_ok_ = true;
    }
    return T;
  }

  colour::FivePointOptions opt_;
  colour::DepthLookupOptions depth_;
  double prior_threshold_px_ = 8.0;
  bool chain_ok_ = false;
  std::uint64_t chain_ref_seq_ = 0, chain_last_seq_ = 0;
  Eigen::Isometry3d T_chain_ = Eigen::Isometry3d::Identity();
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::FivePointNode, "five_point")
