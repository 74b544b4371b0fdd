// box_measure: box dimensioning on a static platform: learns the empty platform, waits
// until one object is still, fits its top plane and footprint in the averaged depth,
// refines the top edges in the colour image and emits length x width x height [mm] with
// 1-sigma each; bad input is an event with a status, never dims (rgbdflow_box, see
// algo/box/README.md). Threading: stateful (one instance).
//   measure: { type: box_measure, inputs: { frame: camera.frame }, params: { still_time_s: 0.5 } }
#include <string>

#include "rgbdflow/box/box_measure.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class BoxMeasureNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "depth + colour of the platform"};
  static constexpr Output<BoxMeasurement> kOut{"measurement", "one event per object / failed platform"};

  static void describe(NodeSpec& s) {
    using O = box::Options;
    s.doc(
        "Measures boxes on a static platform: length x width x height [mm] with uncertainties, "
        "depth-only and colour-refined; bad input gets a status.");
    s.input(kFrame).output(kOut);
    s.param(&O::background_frames, "background_frames", "empty-platform frames learnt").min(1);
    s.param(&O::min_platform_share, "min_platform_share", "platform inliers / image needed").range(0, 1);
    s.param(&O::height_threshold_m, "height_threshold_m", "object pixels are this far above the platform")
        .min(0)
        .unit("m");
    s.param(&O::min_object_px, "min_object_px", "smaller blobs are noise").min(1).unit("px");
    s.param(&O::border_margin_px, "border_margin_px", "an object this near the image edge touches it")
        .min(0)
        .unit("px");
    s.param(&O::still_time_s, "still_time_s", "object still this long before it is measured")
        .min(0)
        .unit("s");
    s.param(&O::still_mask_change, "still_mask_change",
            "share of object pixels that may change between frames")
        .range(0, 1);
    s.param(&O::still_depth_m, "still_depth_m", "median |depth change| on the object allowed")
        .min(0)
        .unit("m");
    s.param(&O::max_average_frames, "max_average_frames", "still depth frames averaged").min(1);
    s.param(&O::noise_c0_m, "noise_c0_m", "depth noise sigma(z) = c0 + c2 z^2: c0").min(0).unit("m");
    s.param(&O::noise_c2, "noise_c2", "c2").min(0).unit("1/m");
    s.param(&O::top_tilt_deg, "top_tilt_deg", "max tilt of the top against the platform")
        .range(0, 45)
        .unit("deg");
    s.param(&O::min_fill, "min_fill", "top points / top rectangle").range(0, 1);
    s.param(&O::max_outside_share, "max_outside_share",
            "share of object points outside the top's footprint (non-box)")
        .range(0, 1);
    s.param(&O::depth_edge_sys_px, "depth_edge_sys_px",
            "systematic depth edge uncertainty per side (edge fattening)")
        .min(0)
        .unit("px");
    s.param(&O::refine_colour, "refine_colour", "refine the top edges in the colour image");
    s.param(&O::edge_search_px, "edge_search_px", "colour edge search half-width; 0: 2 depth pixels")
        .min(0)
        .unit("px");
  }

  explicit BoxMeasureNode(const NodeConfig& c) : measurer_(c.params.bind<box::Options>()) {}

  void process(Context& ctx) override {
    const auto m = measurer_.step(*ctx.get(kFrame), ctx.header_of(kFrame).seq);
    if (!m) return;
    BoxMeasurement out = box::to_box_measurement(*m);
    if (!out.valid())
      ctx.warn("object " + std::to_string(out.object_index) + " at seq " + std::to_string(out.seq) + ": " +
               out.status_name + " (" + out.detail + ")");
    ctx.emit(kOut, std::move(out));
  }

 private:
  box::BoxMeasurer measurer_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::BoxMeasureNode, "box_measure")
