// pauta: global scale between the SFM points and the metric depth points from random
// point-pair distance ratios and the iterative Pauta (3-sigma) rule, eqs. 3-5 of the
// enhanced-mapping method (section 3.4.2).
//
// Inputs:  tie_points TiePoints    triangulation.tie_points (depth: camera frame of ref_seq)
//          frame      RgbdFrame    optional: the depth-to-colour extrinsics (identity without)
// Outputs: scale      ScaleEstimate  one per tie-point message (estimate over the window)
//          tie_points TiePoints      the window's points for besl: sfm in the chain's SFM frame,
//                                    depth in the chain's metric frame "sfm_metric" (the colour
//                                    camera of the chain's first keyframe, metres), same header
// The ratios (eq. 3) are drawn within each keyframe pair, whose depth points share one
// camera frame: distance ratios are rigid-invariant, so the global scale needs no depth
// trajectory (ICP drifts along a corridor, where depth alone is degenerate). The depth
// points are then placed by the scaled SFM pose of their ref keyframe for registration.
// Params:  window        int    0      keyframe pairs accumulated (0 = all of the SFM chain)
//          num_ratios    int    8000   random point pairs (eq. 3)
//          seed          int    1      pair sampling seed
//          per_axis      bool   false  eq. 5: Sx, Sy, Sz instead of one scale
//          sigma_factor  double 3.0    Pauta rule k (eq. 4)
//          reject_points bool   true   drop inconsistent tie points before the final pass
//          max_relative_sigma double 0.1  failure when sigma / scale exceeds it
// Threading: stateful (window), one instance. Use `align: any` when `frame` is connected.
// A new SFM chain (TiePoints::sfm_frame changes) starts a new window: scales of
// different chains are unrelated.
//
//   pauta:
//     type: pauta
//     align: any
//     inputs: { tie_points: tri.tie_points, frame: camera.frame }
//     params: { window: 0, num_ratios: 8000 }
#include <deque>
#include <map>
#include <memory>

#include "pauta/algo/pauta.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class PautaNode : public Node {
 public:
  static constexpr Input<TiePoints> kTies{"tie_points", "SFM points paired with depth points"};
  static constexpr Input<RgbdFrame> kFrame{"frame", "frames, for the depth-to-colour extrinsics", true};
  // Both outputs answer tie points, not frames (the inputs arrive with `align: any`): a
  // frame step says nothing about the tie points of earlier seqs still to come.
  static constexpr Output<ScaleEstimate> kScale{"scale", "global scale over the window", Emits::kLater};
  static constexpr Output<TiePoints> kWindow{
      "tie_points", "the window's tie points, depth in the chain's metric frame", Emits::kLater};

  static void describe(NodeSpec& s) {
    s.doc("Global SFM-to-depth scale from point-pair distance ratios + iterative 3-sigma rule (eqs. 3-5).");
    s.input(kTies).input(kFrame).output(kScale).output(kWindow);
    s.param("window", 0, "keyframe pairs accumulated (0 = the whole SFM chain)").min(0);
    s.param("num_ratios", 8000, "random point pairs drawn (eq. 3)").range(10, 10000000);
    s.param("seed", 1, "pair sampling seed").min(0);
    s.param("per_axis", false, "eq. 5: one scale per axis (assumes SFM and depth axes coincide)");
    s.param("sigma_factor", 3.0, "Pauta rule: reject |S - median| > k sigma (eq. 4)").range(0.5, 10);
    s.param("reject_points", true, "drop tie points whose ratios disagree before the final pass");
    s.param("max_relative_sigma", 0.1, "failure when sigma / scale of the inliers exceeds it").range(0, 10);
    s.param("use_pose", true,
            "accumulate in the world frame of the pose input (false: camera frame, window 1)");
  }

  explicit PautaNode(const NodeConfig& c) : window_(c.params.get<int>("window")) {
    const Params& p = c.params;
    opt_.num_ratios = p.get<int>("num_ratios");
    opt_.seed = static_cast<std::uint64_t>(p.get<std::int64_t>("seed"));
    opt_.per_axis = p.get<bool>("per_axis");
    opt_.sigma_factor = p.get<double>("sigma_factor");
    opt_.reject_points = p.get<bool>("reject_points");
    opt_.max_relative_sigma = p.get<double>("max_relative_sigma");
  }

  void process(Context& ctx) override {
    if (const auto f = ctx.get(kFrame)) T_color_depth_ = f->T_color_depth;
    const auto ties = ctx.get(kTies);
    if (!ties) return;
    if (ties->sfm_frame != chain_) {  // a new SFM chain: scales are unrelated
      chain_ = ties->sfm_frame;
      batches_.clear();
      T_sfm_.clear();
      T_sfm_[ties->ref_seq] = Eigen::Isometry3d::Identity();  // the chain's origin keyframe
    }
    T_sfm_[ties->cur_seq] = ties->T_sfm_cur;
    const auto ref = T_sfm_.find(ties->ref_seq);
    if (ref == T_sfm_.end()) {
      ctx.warn("pauta: keyframe " + std::to_string(ties->ref_seq) + " has no SFM pose in chain " + chain_ +
               "; pair skipped");
      ctx.release(kScale, ctx.header_of(kTies));
      ctx.release(kWindow, ctx.header_of(kTies));
      return;
    }
    batches_.push_back({ties->sfm, ties->depth, ref->second});
    while (window_ > 0 && batches_.size() > static_cast<std::size_t>(window_)) batches_.pop_front();
    estimate(ctx, *ties, ctx.header_of(kTies));
  }

 private:
  struct Batch {
    std::vector<Eigen::Vector3d> sfm, depth;  // depth: depth camera of the ref keyframe
    Eigen::Isometry3d T_sfm_ref;              // colour camera of the ref keyframe, SFM units
  };

  void estimate(Context& ctx, const TiePoints& ties, const Header& header) {
    std::vector<Eigen::Vector3d> sfm, depth;
    std::vector<int> groups;
    for (std::size_t b = 0; b < batches_.size(); ++b) {
      sfm.insert(sfm.end(), batches_[b].sfm.begin(), batches_[b].sfm.end());
      depth.insert(depth.end(), batches_[b].depth.begin(), batches_[b].depth.end());
      groups.insert(groups.end(), batches_[b].sfm.size(), static_cast<int>(b));
    }
    const mapping::PautaResult r = mapping::estimate_scale(sfm, depth, opt_, &groups);
    ScaleEstimate s;
    s.scale = r.scale;
    s.scale_xyz = r.scale_xyz;
    s.per_axis = opt_.per_axis;
    s.valid = r.valid;
    s.status = r.status + " (" + std::to_string(r.points_kept) + " of " + std::to_string(r.points_in) +
               " tie points over " + std::to_string(batches_.size()) + " pairs)";
    s.ratios_used = r.isotropic.ratios;
    s.inliers = r.isotropic.inliers;
    s.sigma = r.isotropic.sigma;
    s.iterations = r.isotropic.iterations;
    // Depth points into the chain's metric frame: the ref keyframe's SFM pose with its
    // translation scaled to metres, after the depth-to-colour extrinsics.
    auto out = std::make_shared<TiePoints>();
    out->sfm_frame = chain_;
    out->depth_frame = "sfm_metric";
    out->ref_seq = ties.ref_seq;
    out->cur_seq = ties.cur_seq;
    out->T_sfm_cur = ties.T_sfm_cur;
    out->sfm = std::move(sfm);
    out->depth.reserve(depth.size());
    const double scale = r.valid ? r.scale : 1.0;
    for (const auto& b : batches_) {
      Eigen::Isometry3d T = b.T_sfm_ref;
      T.translation() *= scale;
      const Eigen::Isometry3d T_metric_depth = T * T_color_depth_;
      for (const auto& d : b.depth) out->depth.push_back(T_metric_depth * d);
    }
    ctx.emit(kScale, std::move(s), header);
    ctx.emit(kWindow, std::shared_ptr<const TiePoints>(std::move(out)), header);
  }

  int window_;
  mapping::PautaOptions opt_;
  std::string chain_;
  std::deque<Batch> batches_;
  std::map<std::uint64_t, Eigen::Isometry3d> T_sfm_;  // keyframe seq -> colour camera in the SFM frame
  Eigen::Isometry3d T_color_depth_ = Eigen::Isometry3d::Identity();
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PautaNode, "pauta")
