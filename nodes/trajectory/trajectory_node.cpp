// trajectory: the absolute camera trajectory of every frame by eq. 11 of the
// enhanced-mapping method (section 3.4.4): each keyframe's SFM pose, scaled (pauta) and
// registered into the depth world frame (besl), then the ICP motion from that keyframe,
// corrected towards the next keyframe (between_keyframes: bracket); at end of stream the
// final trajectory (keyframe pose graph, or final: eq11) and the SFM and depth clouds.
// sfm_points (scaled, registered SFM points beyond the depth range) carries the last
// pose's header; one instance, `align: any`.
//   trajectory: { type: trajectory, align: any, inputs: { pose: icp.pose, relative: icp.relative,
//                 tie_points: tri.tie_points, registration: besl.registration, frame: camera.frame } }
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
  // A pose leaves once a registered keyframe follows (<= max_lag_frames later): Emits::kLater.
  static constexpr Output<PoseStamped> kPose{"pose", "absolute T_world_camera of every frame", Emits::kLater};
  static constexpr Output<PoseStamped> kFinalPose{
      "final_pose", "at end of stream: every frame, pose graph (or eq. 11 with the final registrations)"};
  static constexpr Output<PointCloud> kSfmPoints{
      "sfm_points", "far SFM points, at end with the last pose's seq", Emits::kLater};
  static constexpr Output<PointCloud> kDepthPoints{"depth_points",
                                                   "depth points placed with the absolute poses"};

  static void describe(NodeSpec& s) {
    using T = mapping::TrajectoryOptions;
    using C = mapping::CloudOptions;
    s.doc("Absolute camera trajectory for every frame (eq. 11) and the SFM / depth point clouds.");
    s.input(kDepthPose).input(kRelative).input(kTies).input(kRegistration).input(kFrame);
    s.output(kPose).output(kFinalPose).output(kSfmPoints).output(kDepthPoints);
    s.param(&T::mode, "mode", {{"sfm", T::Mode::kSfm}, {"icp", T::Mode::kIcp}},
            "sfm: eq. 11; icp: the depth trajectory unchanged");
    s.param(&T::between, "between_keyframes",
            {{"bracket", T::Between::kBracket}, {"forward", T::Between::kForward}},
            "frames between keyframes: bracket (ICP motion corrected towards the next keyframe) | forward "
            "(eq. 11 as written: ICP motion from the preceding keyframe)");
    const auto ranged = [&s](auto member, const char* name, const char* doc, double lo, double hi,
                             const char* unit = "") { s.param(member, name, doc).range(lo, hi).unit(unit); };
    ranged(&T::max_lag_frames, "max_lag_frames", "a frame waits at most this long for a registration", 0,
           1e9);
    s.param(&T::final_mode, "final", {{"pose_graph", T::Final::kPoseGraph}, {"eq11", T::Final::kEq11}},
            "final trajectory: keyframe pose graph | eq. 11 again with the final registrations");
    ranged(&T::graph_keyframe_frames, "graph_keyframe_frames", "a depth keyframe every this many frames", 1,
           1e6);
    ranged(&T::depth_sigma_m, "depth_sigma_m", "depth edge: per-frame sigma of the ICP information", 1e-6, 1,
           "m");
    ranged(&T::colour_sigma_m, "colour_sigma_m", "colour edge: translation sigma", 1e-6, 10, "m");
    ranged(&T::colour_sigma_deg, "colour_sigma_deg", "colour edge: rotation sigma", 1e-4, 90, "deg");
    s.param(&T::registration_edges, "registration_edges", "also edges chain origin -> keyframe (Besl)");
    s.param(&mapping::PoseGraphOptions::loss, "graph_loss", mapping::robust_loss_names(),
            "colour edges' loss");
    ranged(&mapping::PoseGraphOptions::loss_scale, "graph_loss_scale", "robust beyond (sigmas)", 0.1, 100);
    ranged(&C::cloud_voxel_m, "cloud_voxel_m", "voxel of the output clouds", 1e-4, 10, "m");
    ranged(&C::depth_stride, "depth_stride", "pixel stride of the depth cloud", 1, 64);
    ranged(&C::depth_max_m, "depth_max_m", "farther depth is not put in the depth cloud", 0.1, 100, "m");
  }

  explicit TrajectoryNode(const NodeConfig& c)
      : traj_(options(c.params), c.params.bind<mapping::CloudOptions>()) {}

  void process(Context& ctx) override {
    if (const auto f = ctx.get(kFrame)) traj_.add_frame(ctx.header_of(kFrame).seq, f);
    if (const auto p = ctx.get(kDepthPose)) {
      const Header& h = ctx.header_of(kDepthPose);
      traj_.add_depth_pose(h.seq, p->stamp_s, p->T_world_camera);
      headers_[h.seq] = h;
    }
    if (const auto r = ctx.get(kRelative); r && r->valid)
      traj_.add_depth_information(r->cur_seq, r->information, r->inliers);
    if (const auto t = ctx.get(kTies)) traj_.add_tie_points(ctx.header_of(kTies).seq, *t);
    if (const auto r = ctx.get(kRegistration)) traj_.add_registration(ctx.header_of(kRegistration).seq, *r);
    emit_ready(ctx, false);
  }

  void flush(Context& ctx) override {
    emit_ready(ctx, true);
    mapping::FinalReport report;
    for (const auto& f : traj_.finish(&report))
      if (const auto h = headers_.find(f.seq); h != headers_.end()) ctx.emit(kFinalPose, pose(f), h->second);
    if (report.graph && !report.result.solved) ctx.warn("trajectory: " + report.summary());
    ctx.emit(kSfmPoints, traj_.sfm_points(), last_ ? *last_ : ctx.header());
    ctx.emit(kDepthPoints, traj_.depth_points());
  }

 private:
  static mapping::TrajectoryOptions options(const Params& p) {
    auto o = p.bind<mapping::TrajectoryOptions>();
    o.graph = p.bind<mapping::PoseGraphOptions>();
    return o;
  }
  static PoseStamped pose(const mapping::TrajectorySample& s) {
    return {s.T_world_camera, s.stamp_s, true, s.source};
  }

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
