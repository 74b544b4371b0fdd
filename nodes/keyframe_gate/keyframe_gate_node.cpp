// keyframe_gate: which frames the colour front end detects and matches, decided before
// detection: a new colour keyframe when the share of the keyframe's Shi-Tomasi corners
// still tracked by KLT drops below `min_tracked_share`, or (optional, `min_overlap` > 0
// with `relative` connected) when the share of its depth samples the colour camera still
// sees under the ICP motion drops below `min_overlap`, or after `max_gap` frames. Wire
// `decision` into the sift node's `gate` input; the matcher then makes a keyframe of
// every detected frame (`keyframe_max_gap: 1`). Threading: stateful: one instance.
//
//   gate: { type: keyframe_gate, inputs: { frame: camera.frame } }
#include "rgbdflow/features/keyframe_gate.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class KeyframeGateNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame: depth of the keyframe, colour camera"};
  static constexpr Input<RelativePose> kRelative{"relative", "metric depth motion T_prev_cur (icp.relative)",
                                                 true};
  static constexpr Output<DetectDecision> kDecision{"decision", "detect this frame or not, one per frame"};

  static void describe(NodeSpec& s) {
    using O = colour::KeyframeGateOptions;
    s.doc("Colour keyframes chosen before detection: KLT-tracked corner share, depth-motion overlap, gap.");
    s.input(kFrame).input(kRelative).output(kDecision);
    s.param(&O::min_tracked_share, "min_tracked_share",
            "new keyframe when tracked / keyframe corners drop below; 0 = off")
        .range(0, 1);
    s.param(&O::max_corners, "max_corners", "Shi-Tomasi corners per keyframe").range(1, 100000);
    s.param(&O::corner_quality, "corner_quality", "corner response / best response at least").range(1e-6, 1);
    s.param(&O::min_corner_distance_px, "min_corner_distance_px", "between corners")
        .range(0, 1000)
        .unit("px");
    s.param(&O::klt_window_px, "klt_window_px", "Lucas-Kanade window side").range(3, 101).unit("px");
    s.param(&O::klt_levels, "klt_levels", "KLT pyramid levels (1 = full resolution)").range(1, 8);
    s.param(&O::min_overlap, "min_overlap",
            "new keyframe when the share of keyframe depth samples in view drops below; 0 = off")
        .range(0, 1);
    s.param(&O::max_gap, "max_gap", "new keyframe after this many frames; 0 = off").min(0).unit("frames");
    s.param(&O::min_gap, "min_gap", "never a new keyframe sooner").min(1).unit("frames");
    s.param(&O::sample_step_px, "sample_step_px", "keyframe depth samples every N pixels")
        .range(1, 256)
        .unit("px");
    s.param(&O::max_depth_m, "max_depth_m", "farther depth samples are not used; 0 = all")
        .range(0, 100)
        .unit("m");
    s.param(&O::detect_on_invalid, "detect_on_invalid",
            "min_overlap > 0, depth motion invalid or missing: a keyframe (counted); false: hold the motion");
  }

  explicit KeyframeGateNode(const NodeConfig& c) : gate_(c.params.bind<colour::KeyframeGateOptions>()) {}

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    const auto relative = ctx.get(kRelative);
    ctx.emit(kDecision, gate_.add(ctx.header_of(kFrame).seq, *frame, relative.get()));
  }

  void flush(Context& ctx) override {
    if (gate_.invalid_motions() > 0)
      ctx.warn("keyframe_gate: " + std::to_string(gate_.invalid_motions()) +
               " frames without a valid depth motion (" + std::to_string(gate_.keyframes()) + " keyframes)");
  }

 private:
  colour::KeyframeGate gate_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::KeyframeGateNode, "keyframe_gate")
