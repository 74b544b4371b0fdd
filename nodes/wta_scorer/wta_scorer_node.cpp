// wta_scorer: winner-take-all quality of each frame: spectral sharpness, flatness =
// plane area / depth error, fitness = overlap / error against the global WTA plane map
// built from the posed frames (rgbdflow_quality, wta_scorer.hpp). Frames under the gates
// are marked gated and not passed on through `frame`.
// Threading: stateful (running medians, plane map), one instance.
//   score:
//     type: wta_scorer
//     inputs: { frame: camera.frame, planes: planes.planes, pose: gt.pose }
//     params: { min_sharpness_ratio: 0.8 }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/quality/wta_scorer.hpp"

namespace rgbdflow {

class WtaScorerNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrameIn{"frame", "RGB-D frame (colour used for sharpness)"};
  static constexpr Input<Planes> kPlanes{"planes", "planes of the frame (flatness)", true};
  static constexpr Input<PoseStamped> kPose{"pose", "T_world_camera of the frame (fitness, plane map)", true};
  static constexpr Output<Quality> kQuality{"quality", "per-frame quality (vdb_fusion mode wta)"};
  static constexpr Output<PlaneQualities> kPlaneQuality{"plane_quality", "per-plane flatness and fitness"};
  static constexpr Output<RgbdFrame> kFrameOut{"frame", "frames that were not gated"};
  static constexpr Output<PlaneMap> kMap{"map", "global winner-take-all plane map"};
  static constexpr Output<PointCloud> kMapCloud{"map_cloud", "plane-map cells, coloured per plane"};

  static void describe(NodeSpec& s) {
    using S = wta::SharpnessOptions;
    using G = wta::GateOptions;
    using M = planes::WtaMapOptions;
    s.doc("Winner-take-all frame quality (sharpness, flatness, fitness), gating and the WTA plane map.");
    s.input(kFrameIn).input(kPlanes).input(kPose);
    s.output(kQuality).output(kPlaneQuality).output(kFrameOut).output(kMap).output(kMapCloud);
    s.param(&S::threshold, "threshold", "threshold on the normalised log spectrum").range(0.01, 0.99);
    s.param(&S::max_side_px, "max_side_px",
            "shrink the image first so its longer side is at most this; 0: off")
        .min(0)
        .unit("px");
    s.param(&G::min_sharpness, "min_sharpness", "absolute sharpness gate; 0: off").range(0, 1);
    s.param(&G::min_sharpness_ratio, "min_sharpness_ratio",
            "gate below this share of the running median sharpness; 0: off")
        .range(0, 1);
    s.param(&G::min_flatness_m, "min_flatness_m", "absolute frame-flatness gate; 0: off").min(0).unit("m");
    s.param(&G::min_flatness_ratio, "min_flatness_ratio",
            "gate below this share of the running median flatness; 0: off")
        .range(0, 1);
    s.param(&G::history, "history", "frames in the running medians").range(1, 1000);
    s.param(&G::error_ref_depth_m, "error_ref_depth_m",
            "frame flatness: plane RMS referred to this depth (noise ~ z^2); 0: raw RMS")
        .min(0)
        .unit("m");
    s.param(&M::cell_m, "cell_m", "plane-map occupancy cell").range(0.001, 1).unit("m");
    s.param(&M::match_angle_deg, "match_angle_deg", "plane-map match: normal angle").range(0, 90).unit("deg");
    s.param(&M::match_offset_m, "match_offset_m", "plane-map match: plane distance").min(0).unit("m");
    s.param(&Emit::map_every, "map_every", "emit the plane map every n frames; 0: only at the end").min(0);
  }

  explicit WtaScorerNode(const NodeConfig& c)
      : scorer_(c.params.bind<wta::SharpnessOptions>(), c.params.bind<wta::GateOptions>(),
                c.params.bind<planes::WtaMapOptions>()),
        emit_(c.params.bind<Emit>()) {}

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrameIn);
    const auto planes = ctx.get(kPlanes);
    const auto pose = ctx.get(kPose);
    wta::ScoredFrame s = scorer_.score(frame->color, planes.get(),
                                       pose && pose->valid ? &pose->T_world_camera : nullptr, frame->index);
    const bool gated = s.quality.gated;
    ctx.emit(kQuality, std::move(s.quality));
    ctx.emit(kPlaneQuality, std::move(s.planes));
    if (!gated) ctx.emit(kFrameOut, frame);
    const std::uint64_t n = scorer_.revision();
    if (emit_.map_every > 0 && n > 0 && n % static_cast<std::uint64_t>(emit_.map_every) == 0)
      ctx.emit(kMap, scorer_.map());
    last_ = ctx.header();
  }

  void flush(Context& ctx) override {
    if (scorer_.plane_map().planes().empty()) return;
    ctx.emit(kMap, scorer_.map(), last_);
    ctx.emit(kMapCloud, scorer_.map_cloud(), last_);
  }

 private:
  struct Emit {
    int map_every = 0;  ///< frames between map emissions; 0: only at the end
  };
  wta::WtaScorer scorer_;
  Emit emit_;
  Header last_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::WtaScorerNode, "wta_scorer")
