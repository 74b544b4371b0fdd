// box_measure: box dimensioning on a static platform (production line). Learns the
// empty platform (robust plane fit of the first `background_frames` depth frames),
// waits until one object has been still for `still_time_s` (foreground mask and depth
// differences between frames), averages the still depth frames, segments the object
// above the platform, fits the top plane (RANSAC + least squares) and the footprint
// (cv::minAreaRect of the top points on the platform, then one line per side through
// the top/non-top pixel boundary), refines the four top edges in the colour image
// (sub-pixel gradient peaks along each projected side, a line fit, rays intersected
// with the top plane) and emits length x width x height [mm] with 1-sigma each.
// Resets when the object leaves. Bad input is an event with a status, never dims.
//
// Inputs:  frame        RgbdFrame       depth [m] + colour + both intrinsics + T_color_depth
// Outputs: measurement  BoxMeasurement  one per object (ok | touching_border |
//                                       multiple_objects | not_a_box | not_stationary)
//                                       and one per failed platform learning (no_platform)
// Params:  background_frames   int     5      empty-platform frames learnt
//          min_platform_share  double  0.5    plane inliers / image needed
//          height_threshold_m  double  0.01   object pixels above the platform [m]
//          min_object_px       int     400    smaller blobs are noise [px]
//          border_margin_px    int     2      object this near the image edge touches it [px]
//          still_time_s        double  0.5    still this long before measuring [s]
//          still_mask_change   double  0.03   share of object pixels that may change per frame
//          still_depth_m       double  0.002  median |depth change| allowed [m]
//          max_average_frames  int     16     still depth frames averaged
//          noise_c0_m, noise_c2 double 0.0001, 0.0025  sigma(z) = c0 + c2 z^2 (uncertainty, tolerances)
//          top_tilt_deg        double  5      max tilt of the top against the platform [deg]
//          min_fill            double  0.85   top points / top rectangle (rectangularity)
//          max_outside_share   double  0.1    object points outside the top's footprint
//          depth_edge_sys_px   double  0.5    systematic depth edge uncertainty per side [px]
//          refine_colour       bool    true   refine the edges in the colour image
//          edge_search_px      double  0      colour search half-width (0: 2 depth px) [px]
// Threading: stateful (one instance); about 30-60 ms per 1280x720 frame.
//
//   measure:
//     type: box_measure
//     inputs: { frame: camera.frame }
//     params: { still_time_s: 0.5, height_threshold_m: 0.01 }
//
// Implements the winner-take-all paper's box application: depth gives the box, the
// higher-resolution colour image gives its edges (x = u z / f, Eq. (1), lifted on the top plane).
#include <memory>

#include "box_measure.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class BoxMeasureNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "depth + colour of the platform"};
  static constexpr Output<BoxMeasurement> kOut{"measurement", "one event per object / failed platform"};

  static void describe(NodeSpec& s) {
    s.doc(
        "Measures boxes on a static platform: length x width x height [mm] with uncertainties, "
        "depth-only and colour-refined; bad input gets a status.");
    s.input(kFrame).output(kOut);
    s.param("background_frames", 5, "empty-platform frames learnt").min(1);
    s.param("min_platform_share", 0.5, "platform inliers / image needed").range(0, 1);
    s.param("height_threshold_m", 0.01, "object pixels are this far above the platform").min(0).unit("m");
    s.param("min_object_px", 400, "smaller blobs are noise").min(1).unit("px");
    s.param("border_margin_px", 2, "an object this near the image edge touches it").min(0).unit("px");
    s.param("still_time_s", 0.5, "object still this long before it is measured").min(0).unit("s");
    s.param("still_mask_change", 0.03, "share of object pixels that may change between frames").range(0, 1);
    s.param("still_depth_m", 0.002, "median |depth change| on the object allowed").min(0).unit("m");
    s.param("max_average_frames", 16, "still depth frames averaged").min(1);
    s.param("noise_c0_m", 0.0001, "depth noise sigma(z) = c0 + c2 z^2: c0").min(0).unit("m");
    s.param("noise_c2", 0.0025, "c2").min(0).unit("1/m");
    s.param("top_tilt_deg", 5.0, "max tilt of the top against the platform").range(0, 45).unit("deg");
    s.param("min_fill", 0.85, "top points / top rectangle").range(0, 1);
    s.param("max_outside_share", 0.1, "share of object points outside the top's footprint (non-box)")
        .range(0, 1);
    s.param("depth_edge_sys_px", 0.5, "systematic depth edge uncertainty per side (edge fattening)")
        .min(0)
        .unit("px");
    s.param("refine_colour", true, "refine the top edges in the colour image");
    s.param("edge_search_px", 0.0, "colour edge search half-width; 0: 2 depth pixels").min(0).unit("px");
  }

  explicit BoxMeasureNode(const NodeConfig& c) : measurer_(options(c.params)) {}

  void process(Context& ctx) override {
    const auto f = ctx.get(kFrame);
    box::BoxMeasurer::Frame in{f->depth,
                               f->color,
                               cam(f->depth_camera),
                               cam(f->color_camera),
                               f->T_color_depth,
                               ctx.header_of(kFrame).seq,
                               f->stamp_s};
    const auto m = measurer_.step(in);
    if (!m) return;
    BoxMeasurement out;
    out.status = to_status(m->status);
    out.status_name = box_status_name(out.status);
    out.detail = m->detail;
    out.object_index = m->object_index;
    out.seq = m->seq;
    out.stamp_s = m->stamp_s;
    out.frames_averaged = m->frames_averaged;
    if (out.valid()) {
      out.dims_mm = m->dims_m * 1e3;
      out.sigma_mm = m->sigma_m * 1e3;
      out.depth_only_dims_mm = m->depth_dims_m * 1e3;
      out.depth_only_sigma_mm = m->depth_sigma_m * 1e3;
      out.colour_refined = m->colour_refined;
      out.T_camera_box = m->T_camera_box;
      out.top_rms_mm = m->top_rms_m * 1e3;
    } else {
      ctx.warn("object " + std::to_string(out.object_index) + " at seq " + std::to_string(out.seq) + ": " +
               out.status_name + " (" + out.detail + ")");
    }
    ctx.emit(kOut, std::move(out));
  }

 private:
  static box::Camera cam(const PinholeCamera& c) { return {c.width, c.height, c.fx, c.fy, c.cx, c.cy}; }
  static BoxStatus to_status(box::Status s) {
    switch (s) {
      case box::Status::kNoPlatform:
        return BoxStatus::kNoPlatform;
      case box::Status::kTouchingBorder:
        return BoxStatus::kTouchingBorder;
      case box::Status::kMultipleObjects:
        return BoxStatus::kMultipleObjects;
      case box::Status::kNotABox:
        return BoxStatus::kNotABox;
      case box::Status::kNotStationary:
        return BoxStatus::kNotStationary;
      default:
        return BoxStatus::kOk;
    }
  }
  static box::Options options(const Params& p) {
    box::Options o;
    o.background_frames = p.get<int>("background_frames");
    o.min_platform_share = p.get<double>("min_platform_share");
    o.height_threshold_m = p.get<double>("height_threshold_m");
    o.min_object_px = p.get<int>("min_object_px");
    o.border_margin_px = p.get<int>("border_margin_px");
    o.still_time_s = p.get<double>("still_time_s");
    o.still_mask_change = p.get<double>("still_mask_change");
    o.still_depth_m = p.get<double>("still_depth_m");
    o.max_average_frames = p.get<int>("max_average_frames");
    o.noise_c0_m = p.get<double>("noise_c0_m");
    o.noise_c2 = p.get<double>("noise_c2");
    o.top_tilt_deg = p.get<double>("top_tilt_deg");
    o.min_fill = p.get<double>("min_fill");
    o.max_outside_share = p.get<double>("max_outside_share");
    o.depth_edge_sys_px = p.get<double>("depth_edge_sys_px");
    o.refine_colour = p.get<bool>("refine_colour");
    o.edge_search_px = p.get<double>("edge_search_px");
    return o;
  }
  box::BoxMeasurer measurer_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::BoxMeasureNode, "box_measure")
