// dense_stereo: dense depth from colour between posed keyframes (the PMVS role of the
// enhanced-mapping method), for vdb_fusion's `stereo` input. Keyframes:
// stereo::KeyframeBuffer; each pair's relative pose refined from its SIFT matches
// (stereo::PairRefiner); plane sweep with ZNCC (stereo::plane_sweep, algo/stereo). A
// refused pair, or one swept at the given poses, is a warning with the reason.
// Threading: one instance (the keyframes).
//   stereo: { type: dense_stereo, inputs: { frame: camera.frame, pose: trajectory.pose } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/stereo/keyframes.hpp"
#include "rgbdflow/stereo/pair_refine.hpp"
#include "rgbdflow/stereo/plane_sweep.hpp"

namespace rgbdflow {

class DenseStereoNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "colour image of the frame"};
  static constexpr Input<PoseStamped> kPose{"pose", "estimated T_world_camera (depth camera) of the frame"};
  static constexpr Input<Features> kFeatures{
      "features",
      "SIFT features of the frame (sift.features), not detected again; a frame sift skipped is no keyframe",
      true};
  static constexpr Output<StereoDepth> kDepth{"depth", "dense depth of a keyframe from colour"};

  static void describe(NodeSpec& s) {
    using K = stereo::KeyframeOptions;
    using S = stereo::SweepOptions;
    s.doc("Plane-sweep stereo between keyframes with known poses: dense far-field depth from colour.");
    s.input(kFrame).input(kPose).input(kFeatures).output(kDepth);
    s.param(&K::keyframe_step_m, "keyframe_step_m", "step from the last keyframe that makes one")
        .min(0)
        .unit("m");
    s.param(&K::keyframe_angle_deg, "keyframe_angle_deg", "turn from the last keyframe making one")
        .range(0, 180)
        .unit("deg");
    s.param(&K::min_baseline_m, "min_baseline_m", "shortest baseline to a partner keyframe").min(0).unit("m");
    s.param(&K::max_baseline_m, "max_baseline_m", "longest baseline to a partner keyframe").min(0).unit("m");
    s.param(&K::max_angle_deg, "max_angle_deg", "largest angle of a pair's optical axes")
        .range(0, 180)
        .unit("deg");
    s.param(&K::max_keyframes, "max_keyframes", "keyframes kept").range(2, 1000);
    s.param(&S::scale, "scale", "working resolution relative to the colour image").range(0.05, 1);
    s.param(&S::min_depth_m, "min_depth_m", "nearest depth plane").range(0.05, 1000).unit("m");
    s.param(&S::max_depth_m, "max_depth_m", "wanted depth: farther is dropped").range(0.1, 1000).unit("m");
    s.param(&S::skip_sensor_pixels, "skip_sensor_pixels", "leave the pixels the depth sensor measured to it");
    s.param(&S::sweep_to_infinity, "sweep_to_infinity", "sweep on to infinity, not only to max_depth_m");
    s.param(&S::step_px, "step_px", "largest image motion between planes").range(0.05, 20).unit("px");
    s.param(&S::max_planes, "max_planes", "cap on the number of depth planes").range(8, 1024);
    s.param(&S::window_px, "window_px", "ZNCC window edge (odd)").range(3, 31).unit("px");
    s.param(&S::min_texture, "min_texture", "grey-level std-dev a window needs").range(0, 255);
    s.param(&S::min_zncc, "min_zncc", "photo-consistency threshold").range(-1, 1);
    s.param(&S::uniqueness, "uniqueness", "second-best cost minimum must lie this much higher").range(0, 2);
    s.param(&S::lr_check, "lr_check", "left-right consistency (a second sweep from the other view)");
    s.param(&S::lr_max_px, "lr_max_px", "left-right reprojection tolerance").range(0, 100).unit("px");
    s.param(&S::match_sigma_px, "match_sigma_px", "matching noise of sigma_z").range(0.001, 100).unit("px");
    s.param(&S::max_rel_sigma, "max_rel_sigma", "largest sigma_z / z kept (or the pair refused)")
        .range(1e-4, 1);
    using P = stereo::PairRefineOptions;
    s.param(&P::enabled, "refine", "refine each pair's relative pose from its SIFT matches first");
    s.param(
        &P::fallback, "refine_fallback",
        {{"given_poses", stereo::RefineFallback::kGivenPoses}, {"refuse", stereo::RefineFallback::kRefuse}},
        "a pair not refined: swept at the given poses (warned), or refused");
    s.param(&P::n_features, "refine_features", "strongest SIFT keypoints per image").range(50, 100000);
    s.param(&P::gate_px, "refine_gate_px", "matches this near the given geometry").min(0).unit("px");
    s.param(&P::inlier_px, "refine_inlier_px", "inliers after each round").min(0).unit("px");
    s.param(&P::min_inliers, "refine_min_inliers", "fewer inliers: not refined").range(6, 100000);
    s.param(&P::max_rotation_deg, "refine_max_rotation_deg", "larger turn: not refined").min(0).unit("deg");
    s.param(&P::max_direction_deg, "refine_max_direction_deg", "larger baseline turn: not refined").min(0);
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const auto o = c.params.bind<S>();
      if (o.window_px % 2 == 0) e.error("window_px", "must be odd, got " + std::to_string(o.window_px));
      if (!(o.max_depth_m > o.min_depth_m)) e.error("max_depth_m", "must exceed min_depth_m");
    });
  }

  explicit DenseStereoNode(const NodeConfig& c)
      : sweep_(c.params.bind<stereo::SweepOptions>()),
        keyframes_(c.params.bind<stereo::KeyframeOptions>()),
        refiner_(c.params.bind<stereo::PairRefineOptions>(),  // the features of every kept keyframe
                 static_cast<std::size_t>(c.params.bind<stereo::KeyframeOptions>().max_keyframes) + 1) {}

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    const auto pose = ctx.get(kPose);
    const auto features = ctx.get(kFeatures);
    if (!frame || !pose || !pose->valid || frame->color.empty()) return;
    if (features && !features->detected) return;  // sift's stride: not a keyframe (no message: detect)
    const std::uint64_t seq = ctx.header().seq;
    const Eigen::Isometry3d T_world_color = pose->T_world_camera * frame->T_color_depth.inverse();
    const auto d = keyframes_.add(seq, T_world_color, frame);
    if (d.keyframe && features && refiner_.options().enabled)
      refiner_.add_features(seq, features->keypoints, features->descriptors, features->camera);
    if (!d.keyframe || !d.partner) return;
    const RgbdFrame& o = *d.partner->payload;
    const stereo::PairOutcome r = stereo::refine_and_sweep(
        refiner_, sweep_, seq,
        {frame->color, frame->color_camera, T_world_color, frame->depth, frame->depth_camera,
         frame->T_color_depth},
        d.partner->id,
        {o.color, o.color_camera, d.partner->T_world_camera, o.depth, o.depth_camera, o.T_color_depth});
    if (!r.warning.empty()) ctx.warn(r.warning);
    if (!r.sweep.ok) return;
    const stereo::SweepResult& w = r.sweep;
    ctx.emit(kDepth, StereoDepth{w.depth, w.sigma_m, w.confidence, w.color, w.camera, T_world_color, seq,
                                 d.partner->id, w.baseline_m, r.refine.refined, r.refine.inliers,
                                 r.refine.rotation_change_deg, r.refine.direction_change_deg});
  }

 private:
  stereo::SweepOptions sweep_;
  stereo::KeyframeBuffer<std::shared_ptr<const RgbdFrame>> keyframes_;
  stereo::PairRefiner refiner_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::DenseStereoNode, "dense_stereo")
