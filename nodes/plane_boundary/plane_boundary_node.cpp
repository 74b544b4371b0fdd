// plane_boundary: each plane's boundary traced on the depth label image, matched to
// colour line segments (LSD) in the higher-resolution colour image and lifted back onto
// the plane, X_c = (-d_c / (n_c . r)) r (rgbdflow_planes, plane_boundary.hpp).
// Threading: stateless (may run as `parallel: N`).
//   boundary: { type: plane_boundary, inputs: { frame: camera.frame, planes: planes.planes } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_boundary.hpp"

namespace rgbdflow {

class PlaneBoundaryNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "colour image + calibration"};
  static constexpr Input<Planes> kPlanes{"planes", "planes and label image of the frame"};
  static constexpr Output<PlaneBoundaries> kBoundaries{"boundaries", "refined plane boundaries"};

  static void describe(NodeSpec& s) {
    using O = boundary::BoundaryOptions;
    s.doc("Refines plane boundaries on colour line segments and lifts them onto the planes.")
        .traits(kStateless);
    s.input(kFrame).input(kPlanes).output(kBoundaries);
    s.param(&O::approx_eps_px, "approx_eps_px", "polygon tolerance on the depth image")
        .range(0.1, 50)
        .unit("px");
    s.param(&O::min_region_px, "min_region_px", "smaller plane regions are not traced").min(3).unit("px");
    s.param(&O::min_edge_px, "min_edge_px", "shorter colour edges are not matched").min(1).unit("px");
    s.param(&O::max_angle_deg, "max_angle_deg", "segment vs edge direction").range(0, 45).unit("deg");
    s.param(&O::max_dist_px, "max_dist_px", "segment end points to the edge line").min(0).unit("px");
    s.param(&O::min_segment_px, "min_segment_px", "shorter colour segments are ignored").min(0).unit("px");
  }

  explicit PlaneBoundaryNode(const NodeConfig& c) : o_(c.params.bind<boundary::BoundaryOptions>()) {}

  void process(Context& ctx) override {
    ctx.emit(kBoundaries, boundary::frame_boundaries(*ctx.get(kFrame), *ctx.get(kPlanes), o_));
  }

 private:
  boundary::BoundaryOptions o_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlaneBoundaryNode, "plane_boundary")
