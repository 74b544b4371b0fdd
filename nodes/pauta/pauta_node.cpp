// pauta: global scale between the SFM points and the metric depth points from random
// point-pair distance ratios and the iterative Pauta (3-sigma) rule, eqs. 3-5 of the
// enhanced-mapping method (section 3.4.2), over a window of keyframe pairs of one SFM
// chain; also passes the window on to besl with its depth points in the chain's metric
// frame. Threading: one instance; use `align: any` when `frame` is connected.
//
//   pauta: { type: pauta, align: any, inputs: { tie_points: tri.tie_points, frame: camera.frame } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/scale/scale_window.hpp"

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
    using P = mapping::PautaOptions;
    s.doc("Global SFM-to-depth scale from point-pair distance ratios + iterative 3-sigma rule (eqs. 3-5).");
    s.input(kTies).input(kFrame).output(kScale).output(kWindow);
    s.param(&mapping::ScaleWindowOptions::window, "window",
            "keyframe pairs accumulated (0 = the whole SFM chain)")
        .min(0);
    s.param(&P::num_ratios, "num_ratios", "random point pairs drawn (eq. 3)").range(10, 10000000);
    s.param(&P::seed, "seed", "pair sampling seed");
    s.param(&P::per_axis, "per_axis", "eq. 5: one scale per axis (assumes SFM and depth axes coincide)");
    s.param(&P::sigma_factor, "sigma_factor", "Pauta rule: reject |S - median| > k sigma (eq. 4)")
        .range(0.5, 10);
    s.param(&P::reject_points, "reject_points",
            "drop tie points whose ratios disagree before the final pass");
    s.param(&P::max_relative_sigma, "max_relative_sigma",
            "failure when sigma / scale of the inliers exceeds it")
        .range(0, 10);
  }

  explicit PautaNode(const NodeConfig& c)
      : window_(c.params.bind<mapping::ScaleWindowOptions>(), c.params.bind<mapping::PautaOptions>()) {}

  void process(Context& ctx) override {
    if (const auto f = ctx.get(kFrame)) window_.set_T_color_depth(f->T_color_depth);
    const auto ties = ctx.get(kTies);
    if (!ties) return;
    std::string why;
    auto r = window_.add(*ties, &why);
    if (!r) {
      ctx.warn("pauta: " + why + "; pair skipped");
      ctx.release(kScale, ctx.header_of(kTies));
      ctx.release(kWindow, ctx.header_of(kTies));
      return;
    }
    if (!r->scale.valid)  // the reason a window is refused, counted and shown in the run summary
      ctx.warn("pauta: scale refused over " + std::to_string(window_.pairs()) + " pairs up to keyframe " +
               std::to_string(ties->cur_seq) + ": " + r->scale.status);
    ctx.emit(kScale, std::move(r->scale), ctx.header_of(kTies));
    ctx.emit(kWindow, std::make_shared<const TiePoints>(std::move(r->tie_points)), ctx.header_of(kTies));
  }

 private:
  mapping::ScaleWindow window_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PautaNode, "pauta")
