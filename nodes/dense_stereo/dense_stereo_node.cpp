// dense_stereo: dense depth from colour between keyframes with estimated poses (the
// PMVS role of the enhanced-mapping method): the far field the depth sensor does not
// reach, for vdb_fusion's `stereo` input.
//
// Inputs:  frame  RgbdFrame    colour image, colour camera, depth->colour extrinsics
//          pose   PoseStamped  T_world_camera (depth camera) of the same seq, e.g.
//                              trajectory.pose; invalid -> the frame is not used
// Outputs: depth  StereoDepth  for each keyframe that has a partner: depth, sigma_z and
//                              confidence in its colour camera at `scale` resolution
// Keyframes (algo/keyframes.hpp): a frame >= keyframe_step_m (or keyframe_angle_deg)
//   from the last keyframe becomes one; it is matched against the most recent earlier
//   keyframe at min_baseline_m..max_baseline_m with axes within max_angle_deg.
// Stereo (algo/plane_sweep.hpp): fronto-parallel plane sweep, ZNCC, texture /
//   uniqueness / left-right / sigma_z gates; a pair whose baseline cannot reach
//   max_rel_sigma at max_depth_m is refused (a warning with the reason, counted).
// Threading: one instance (the keyframe buffer is state); the sweep runs on the
//   calling worker (OpenCV may split its image operations).
//
//   stereo:
//     type: dense_stereo
//     inputs: { frame: { from: camera.frame, queue: 40 }, pose: trajectory.pose }
//     params: { min_depth_m: 2.5, max_depth_m: 8.0 }
#include <memory>
#include <string>

#include "dense_stereo/algo/keyframes.hpp"
#include "dense_stereo/algo/plane_sweep.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class DenseStereoNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "colour image of the frame"};
  static constexpr Input<PoseStamped> kPose{"pose", "estimated T_world_camera (depth camera) of the frame"};
  static constexpr Output<StereoDepth> kDepth{"depth", "dense depth of a keyframe from colour"};

  static void describe(NodeSpec& s) {
    s.doc("Plane-sweep stereo between keyframes with known poses: dense far-field depth from colour.");
    s.input(kFrame).input(kPose).output(kDepth);
    s.param("keyframe_step_m", 0.3, "distance from the last keyframe that makes a keyframe").min(0).unit("m");
    s.param("keyframe_angle_deg", 15.0, "rotation from the last keyframe that makes a keyframe")
        .range(0, 180)
        .unit("deg");
    s.param("min_baseline_m", 1.2, "shortest baseline to a partner keyframe").min(0).unit("m");
    s.param("max_baseline_m", 3.0, "longest baseline to a partner keyframe").min(0).unit("m");
    s.param("max_angle_deg", 30.0, "largest angle between the optical axes of a pair")
        .range(0, 180)
        .unit("deg");
    s.param("max_keyframes", 24, "keyframes kept").range(2, 1000);
    s.param("scale", 0.5, "working resolution relative to the colour image").range(0.05, 1);
    s.param("min_depth_m", 2.5, "nearest depth plane").range(0.05, 1000).unit("m");
    s.param("max_depth_m", 8.0, "farthest depth plane: the wanted depth").range(0.1, 1000).unit("m");
    s.param("step_px", 1.0, "largest image motion between neighbouring planes").range(0.05, 20).unit("px");
    s.param("max_planes", 64, "cap on the number of depth planes").range(8, 1024);
    s.param("window_px", 7, "ZNCC window edge (odd)").range(3, 31).unit("px");
    s.param("min_texture", 4.0, "grey-level std-dev a window needs").range(0, 255);
    s.param("min_zncc", 0.7, "photo-consistency threshold").range(-1, 1);
    s.param("uniqueness", 0.1, "second-best cost minimum must lie this much higher").range(0, 2);
    s.param("lr_check", true, "left-right consistency (a second sweep from the other view)");
    s.param("lr_max_px", 1.0, "left-right reprojection tolerance").range(0, 100).unit("px");
    s.param("match_sigma_px", 0.3, "matching noise behind sigma_z").range(0.001, 100).unit("px");
    s.param("max_rel_sigma", 0.02, "largest sigma_z / z kept; pairs that cannot reach it are refused")
        .range(1e-4, 1);
  }

  explicit DenseStereoNode(const NodeConfig& c) : keyframes_(keyframe_options(c.params)) {
    const Params& p = c.params;
    sweep_.scale = p.get<double>("scale");
    sweep_.min_depth_m = p.get<double>("min_depth_m");
    sweep_.max_depth_m = p.get<double>("max_depth_m");
    sweep_.step_px = p.get<double>("step_px");
    sweep_.max_planes = p.get<int>("max_planes");
    sweep_.window_px = p.get<int>("window_px");
    sweep_.min_texture = p.get<double>("min_texture");
    sweep_.min_zncc = p.get<double>("min_zncc");
    sweep_.uniqueness = p.get<double>("uniqueness");
    sweep_.lr_check = p.get<bool>("lr_check");
    sweep_.lr_max_px = p.get<double>("lr_max_px");
    sweep_.match_sigma_px = p.get<double>("match_sigma_px");
    sweep_.max_rel_sigma = p.get<double>("max_rel_sigma");
    if (sweep_.window_px % 2 == 0)
      throw DataError("dense_stereo '" + c.name + "': window_px must be odd, got " +
                      std::to_string(sweep_.window_px));
    if (!(sweep_.max_depth_m > sweep_.min_depth_m))
      throw DataError("dense_stereo '" + c.name + "': max_depth_m must exceed min_depth_m");
  }

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    const auto pose = ctx.get(kPose);
    if (!frame || !pose || !pose->valid || frame->color.empty()) return;
    const Eigen::Isometry3d T_world_color = pose->T_world_camera * frame->T_color_depth.inverse();
    const auto d = keyframes_.add(ctx.header().seq, T_world_color, frame);
    if (!d.keyframe || !d.partner) return;
    const stereo::SweepResult r = stereo::plane_sweep(
        view(*frame, T_world_color), view(*d.partner->payload, d.partner->T_world_camera), sweep_);
    if (!r.ok) {
      ctx.warn("keyframe " + std::to_string(ctx.header().seq) + " with " + std::to_string(d.partner->id) +
               ": refused, " + r.status);
      return;
    }
    auto out = std::make_shared<StereoDepth>();
    out->depth = r.depth;
    out->sigma_m = r.sigma_m;
    out->confidence = r.confidence;
    out->color = r.color;
    out->camera = {r.camera.width, r.camera.height, r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy};
    out->T_world_camera = T_world_color;
    out->ref_seq = ctx.header().seq;
    out->src_seq = d.partner->id;
    out->baseline_m = r.baseline_m;
    ctx.emit(kDepth, std::shared_ptr<const StereoDepth>(std::move(out)));
  }

 private:
  static stereo::KeyframeOptions keyframe_options(const Params& p) {
    stereo::KeyframeOptions o;
    o.keyframe_step_m = p.get<double>("keyframe_step_m");
    o.keyframe_angle_deg = p.get<double>("keyframe_angle_deg");
    o.min_baseline_m = p.get<double>("min_baseline_m");
    o.max_baseline_m = p.get<double>("max_baseline_m");
    o.max_angle_deg = p.get<double>("max_angle_deg");
    o.max_keyframes = p.get<int>("max_keyframes");
    return o;
  }

  static stereo::View view(const RgbdFrame& f, const Eigen::Isometry3d& T_world_color) {
    const PinholeCamera& c = f.color_camera;
    return {f.color, {c.width, c.height, c.fx, c.fy, c.cx, c.cy}, T_world_color};
  }

  stereo::SweepOptions sweep_;
  stereo::KeyframeBuffer<std::shared_ptr<const RgbdFrame>> keyframes_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::DenseStereoNode, "dense_stereo")
