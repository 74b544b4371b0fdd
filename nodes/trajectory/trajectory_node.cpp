// trajectory: every frame's absolute pose (section 3.4.4; algo/trajectory's pose graph) and the clouds.
#include <map>
#include <optional>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/trajectory/trajectory_builder.hpp"

namespace rgbdflow {

class TrajectoryNode : public Node {
 public:
  static constexpr Input<PoseStamped> kDepthPose{"pose", "depth (ICP) trajectory"};
  static constexpr Input<RelativePose> kRelative{"relative", "depth motion with its ICP information", true};
  static constexpr Input<TiePoints> kTies{"tie_points", "keyframe SFM poses and far SFM points", true};
  static constexpr Input<Registration> kRegistration{"registration", "scale + T_depth_sfm (besl)", true};
  static constexpr Input<RgbdFrame> kFrame{"frame", "frames for the depth cloud", true};
  static constexpr Input<RelativePose> kLoops{"loops", "loop closures, one answer per frame", true};
  static constexpr Input<RelativePose> kFeatures{"feature_motion", "frame vs keyframe, one per frame", true};
  static constexpr Output<PoseStamped> kPose{"pose", "each frame, once colour has answered", Emits::kLater};
  static constexpr Output<PoseStamped> kFinalPose{"final_pose", "at end: every frame (pose graph or eq. 11)"};
  static constexpr Output<PointCloud> kSfmPoints{"sfm_points", "far SFM points, at end", Emits::kLater};
  static constexpr Output<PointCloud> kDepthPoints{"depth_points", "depth points at the absolute poses"};
  static constexpr Output<Report> kReport{"report", "at end of stream: the pose graph's edges and refusals"};

  static void describe(NodeSpec& s) {
    using T = mapping::TrajectoryOptions;
    using C = mapping::CloudOptions;
    s.doc("Absolute camera trajectory for every frame (eq. 11) and the SFM / depth point clouds.");
    s.input(kDepthPose).input(kRelative).input(kTies).input(kRegistration);
    s.input(kFrame).input(kLoops).input(kFeatures);
    s.output(kPose).output(kFinalPose).output(kSfmPoints).output(kDepthPoints).output(kReport);
    s.param(&T::mode, "mode", {{"sfm", T::Mode::kSfm}, {"icp", T::Mode::kIcp}}, "sfm | icp: depth unchanged");
    s.param(&T::between, "between_keyframes", mapping::between_names(),
            "ICP motion corrected towards the next keyframe | forward (eq. 11)");
    const auto ranged = [&s](auto member, const char* name, const char* doc, double lo, double hi,
                             const char* unit = "") { s.param(member, name, doc).range(lo, hi).unit(unit); };
    ranged(&T::max_lag_frames, "max_lag_frames", "a frame waits at most this for the colour chain", 0, 1e9);
    s.param(&T::streaming, "streaming", mapping::streaming_names(),
            "streaming poses: the pose graph up to the colour answer that covers them | eq. 11");
    s.param(&T::release, "release", mapping::release_names(), "next answer | own | own if ICP sees all");
    s.param(&T::final_mode, "final", mapping::final_names(),
            "final trajectory: keyframe pose graph | eq. 11 again with the final registrations");
    ranged(&T::graph_keyframe_frames, "graph_keyframe_frames", "a depth vertex every N frames", 1, 1e6);
    ranged(&T::depth_sigma_m, "depth_sigma_m", "per-frame sigma of the ICP information", 1e-6, 1, "m");
    ranged(&T::colour_sigma_m, "colour_sigma_m", "colour edge: translation sigma", 1e-6, 10, "m");
    ranged(&T::colour_sigma_deg, "colour_sigma_deg", "colour edge: rotation sigma", 1e-4, 90, "deg");
    s.param(&T::colour_full_translation, "colour_full_translation", "colour translation on all axes");
    ranged(&T::colour_weight_rounds, "colour_weight_rounds", "colour sigmas from residuals: rounds", 0, 20);
    ranged(&T::colour_gate_p, "colour_gate_p", "depth consistency gate (0 = off)", 0, 0.5);
    ranged(&T::loop_gate_p, "loop_gate_p", "depth consistency gate of loop edges (0 = off)", 0, 0.5);
    ranged(&T::feature_gate_p, "feature_gate_p", "depth consistency gate of feature edges (0 = off)", 0, 0.5);
    ranged(&T::degenerate_share, "degenerate_share", "ICP's weak axes: feature edges, open gates", 0, 1);
    s.param(&T::registration_edges, "registration_edges", "also edges chain origin -> keyframe (Besl)");
    s.param(&T::diagnostic_gt_colour_rotation, "diagnostic_gt_colour_rotation", "colour rotations from GT");
    s.param(&T::streaming_loops, "streaming_loops", "loop edges in streaming solves too (else final only)");
    s.param(&mapping::PoseGraphOptions::loss, "graph_loss", mapping::robust_loss_names(), "colour loss");
    ranged(&mapping::PoseGraphOptions::loss_scale, "graph_loss_scale", "robust beyond (sigmas)", 0.1, 100);
    s.param(&mapping::PoseGraphOptions::warm_start, "graph_warm_start", "least squares, then the loss");
    ranged(&C::cloud_voxel_m, "cloud_voxel_m", "voxel of the output clouds", 1e-4, 10, "m");
    ranged(&C::depth_stride, "depth_stride", "pixel stride of the depth cloud", 1, 64);
    ranged(&C::depth_max_m, "depth_max_m", "farther depth is not put in the depth cloud", 0.1, 100, "m");
  }

  explicit TrajectoryNode(const NodeConfig& c)
      : traj_(c.params.bind<mapping::TrajectoryOptions>(), c.params.bind<mapping::PoseGraphOptions>(),
              c.params.bind<mapping::CloudOptions>()) {
    traj_.set_waits(c.connected(kRelative), c.connected(kFrame), c.connected(kLoops), c.connected(kFeatures));
  }

  void process(Context& ctx) override {
    if (const auto f = ctx.get(kFrame)) traj_.add_frame(ctx.header_of(kFrame).seq, f);
    if (const auto p = ctx.get(kDepthPose)) {
      const Header& h = ctx.header_of(kDepthPose);
      traj_.add_depth_pose(h.seq, p->stamp_s, p->T_world_camera);
      headers_[h.seq] = h;
    }
    if (const auto r = ctx.get(kRelative)) {
      traj_.add_depth_motion(*r);
      traj_.add_information_upto(ctx.header_of(kRelative).seq);
    }
    if (const auto t = ctx.get(kTies)) traj_.add_tie_points(ctx.header_of(kTies).seq, *t);
    if (const auto r = ctx.get(kRegistration)) traj_.add_registration(ctx.header_of(kRegistration).seq, *r);
    if (const auto l = ctx.get(kLoops)) traj_.add_loop(ctx.header_of(kLoops).seq, *l);
    if (const auto m = ctx.get(kFeatures)) traj_.add_feature_motion(ctx.header_of(kFeatures).seq, *m);
    traj_.set_colour_progress(ctx.input_complete_upto(kTies));
    emit_ready(ctx, false);
  }

  void flush(Context& ctx) override {
    emit_ready(ctx, true);
    mapping::FinalReport report;
    for (const auto& f : traj_.finish(&report))
      if (const auto h = headers_.find(f.seq); h != headers_.end()) ctx.emit(kFinalPose, pose(f), h->second);
    for (const auto& why : mapping::trajectory_warnings(report, traj_.trajectory()))
      ctx.warn("trajectory: " + why);
    ctx.emit(kReport, mapping::trajectory_report(report, traj_.trajectory()));
    ctx.emit(kSfmPoints, traj_.sfm_points(), last_ ? *last_ : ctx.header());
    ctx.emit(kDepthPoints, traj_.depth_points());
  }

 private:
  static PoseStamped pose(const auto& s) { return {s.T_world_camera, s.stamp_s, true, s.source}; }

  void emit_ready(Context& ctx, bool flush) {
    for (const auto& s : traj_.take_ready(flush)) {
      if (last_) ctx.release(kSfmPoints, *last_);
      last_ = headers_.at(s.seq);
      ctx.emit(kPose, pose(s), *last_);
    }
  }

  mapping::TrajectoryBuilder traj_;
  std::map<std::uint64_t, Header> headers_;  ///< of every depth pose
  std::optional<Header> last_;               ///< of the last pose emitted
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TrajectoryNode, "trajectory")
