// plane_boundary: each plane's boundary traced on the depth label image, projected
// into the (higher-resolution) colour image through T_color_depth and the colour
// intrinsics, matched to colour line segments (cv::LineSegmentDetector) and lifted
// back to 3-D by intersecting the colour viewing rays with the plane.
//
// Inputs:  frame       RgbdFrame        colour image, both intrinsics, T_color_depth
//          planes      Planes           planes + label image of the same frame
// Outputs: boundaries  PlaneBoundaries  per plane: traced polygon [depth px], refined polygon
//                                       [colour px], its 3-D vertices (depth frame) [m], matched edges
// Params:  approx_eps_px   double 2    polygon tolerance on the depth image [px]
//          min_region_px   int    400  smaller regions are not traced [depth px]
//          min_edge_px     double 15   shorter edges are not matched [colour px]
//          max_angle_deg   double 4    segment vs edge direction [deg]
//          max_dist_px     double 8    segment end points to the edge line [colour px]
//          min_segment_px  double 10   shorter colour segments are ignored [colour px]
// Threading: stateless (may run as `parallel: N`); LSD dominates (~40 ms at 640x480).
//
//   boundary:
//     type: plane_boundary
//     inputs: { frame: camera.frame, planes: planes.planes }
//
// Implements X_c = (-d_c / (n_c . r)) r, r = K_c^-1 (u, v, 1), n_c = R n, d_c = d - n_c . t.
#include "plane_boundary/algo/plane_boundary.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class PlaneBoundaryNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "colour image + calibration"};
  static constexpr Input<Planes> kPlanes{"planes", "planes and label image of the frame"};
  static constexpr Output<PlaneBoundaries> kBoundaries{"boundaries", "refined plane boundaries"};

  static void describe(NodeSpec& s) {
    s.doc("Refines plane boundaries on colour line segments and lifts them onto the planes.")
        .traits(kStateless);
    s.input(kFrame).input(kPlanes).output(kBoundaries);
    s.param("approx_eps_px", 2.0, "polygon tolerance on the depth image").range(0.1, 50).unit("px");
    s.param("min_region_px", 400, "smaller plane regions are not traced").min(3).unit("px");
    s.param("min_edge_px", 15.0, "shorter colour edges are not matched").min(1).unit("px");
    s.param("max_angle_deg", 4.0, "segment vs edge direction").range(0, 45).unit("deg");
    s.param("max_dist_px", 8.0, "segment end points to the edge line").min(0).unit("px");
    s.param("min_segment_px", 10.0, "shorter colour segments are ignored").min(0).unit("px");
  }

  explicit PlaneBoundaryNode(const NodeConfig& c) {
    const Params& p = c.params;
    o_.approx_eps_px = p.get<double>("approx_eps_px");
    o_.min_region_px = p.get<int>("min_region_px");
    o_.min_edge_px = p.get<double>("min_edge_px");
    o_.max_angle_deg = p.get<double>("max_angle_deg");
    o_.max_dist_px = p.get<double>("max_dist_px");
    o_.min_segment_px = p.get<double>("min_segment_px");
  }

  void process(Context& ctx) override {
    const auto f = ctx.get(kFrame);
    const auto pl = ctx.get(kPlanes);
    std::vector<boundary::PlaneInput> in;
    for (const auto& p : pl->planes) in.push_back({p.label, p.normal, p.d});
    const auto& d = f->depth_camera;
    const auto& c = f->color_camera;
    const boundary::BoundaryResult r = boundary::refine_boundaries(
        pl->labels, in, {d.fx, d.fy, d.cx, d.cy}, boundary::detect_segments(f->color),
        {c.fx, c.fy, c.cx, c.cy}, f->T_color_depth, o_);
    PlaneBoundaries out;
    out.index = f->index;
    for (const auto& b : r.boundaries)
      out.boundaries.push_back({b.label, b.depth_px, b.color_px, b.points, b.edge_matched});
    ctx.emit(kBoundaries, std::move(out));
  }

 private:
  boundary::BoundaryOptions o_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlaneBoundaryNode, "plane_boundary")
