// trajectory: the absolute camera trajectory of every frame by eq. 11 of the
// enhanced-mapping method (section 3.4.4): each keyframe's SFM pose, scaled (pauta) and
// registered into the depth world frame (besl), then the ICP motion from that keyframe
// to each following frame, corrected towards the next keyframe (between_keyframes:
// bracket); at end of stream every pose again with the final registrations, and the
// SFM and depth clouds. Threading: one instance; use `align: any`.
//
//   trajectory: { type: trajectory, align: any, inputs: { pose: icp.pose, tie_points: tri.tie_points,
//                 registration: besl.registration, frame: camera.frame } }
#include <map>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/trajectory/trajectory_builder.hpp"

namespace rgbdflow {

class TrajectoryNode : public Node {
 public:
  static constexpr Input<PoseStamped> kDepthPose{"pose", "depth (ICP) trajectory"};
  static constexpr Input<TiePoints> kTies{"tie_points", "keyframe SFM poses and far SFM points", true};
  static constexpr Input<Registration> kRegistration{"registration", "scale + T_depth_sfm (besl)", true};
  static constexpr Input<RgbdFrame> kFrame{"frame", "frames for the depth cloud", true};
  // A frame's pose leaves once a registered keyframe follows it (at most max_lag_frames
  // later): declared Emits::kLater, so a consumer joining frames with poses by seq waits.
  static constexpr Output<PoseStamped> kPose{"pose", "absolute T_world_camera of every frame", Emits::kLater};
  static constexpr Output<PoseStamped> kFinalPose{
      "final_pose", "at end of stream: every frame with the final registrations"};
  static constexpr Output<PointCloud> kSfmPoints{"sfm_points",
                                                 "scaled, registered SFM points beyond depth range"};
  static constexpr Output<PointCloud> kDepthPoints{"depth_points",
                                                   "depth points placed with the absolute poses"};

  static void describe(NodeSpec& s) {
    using T = mapping::TrajectoryOptions;
    using C = mapping::CloudOptions;
    s.doc("Absolute camera trajectory for every frame (eq. 11) and the SFM / depth point clouds.");
    s.input(kDepthPose).input(kTies).input(kRegistration).input(kFrame);
    s.output(kPose).output(kFinalPose).output(kSfmPoints).output(kDepthPoints);
    s.param(&T::mode, "mode", {{"sfm", T::Mode::kSfm}, {"icp", T::Mode::kIcp}},
            "sfm: eq. 11; icp: the depth trajectory unchanged");
    s.param(&T::between, "between_keyframes",
            {{"bracket", T::Between::kBracket}, {"forward", T::Between::kForward}},
            "frames between keyframes: bracket (ICP motion corrected towards the next keyframe) | forward "
            "(eq. 11 as written: ICP motion from the preceding keyframe)");
    s.param(&T::max_lag_frames, "max_lag_frames",
            "a frame waits at most this many frames for a registered keyframe")
        .min(0);
    s.param(&C::cloud_voxel_m, "cloud_voxel_m", "voxel of the output clouds").range(1e-4, 10).unit("m");
    s.param(&C::depth_stride, "depth_stride", "pixel stride of the depth cloud").range(1, 64);
    s.param(&C::depth_max_m, "depth_max_m", "farther depth is not put in the depth cloud")
        .range(0.1, 100)
        .unit("m");
  }

  explicit TrajectoryNode(const NodeConfig& c)
      : traj_(c.params.bind<mapping::TrajectoryOptions>(), c.params.bind<mapping::CloudOptions>()) {}

  void process(Context& ctx) override {
    if (const auto f = ctx.get(kFrame)) traj_.add_frame(ctx.header_of(kFrame).seq, f);
    if (const auto p = ctx.get(kDepthPose)) {
      const Header& h = ctx.header_of(kDepthPose);
      traj_.add_depth_pose(h.seq, p->stamp_s, p->T_world_camera);
      headers_[h.seq] = h;
      all_headers_[h.seq] = h;
    }
    if (const auto t = ctx.get(kTies)) traj_.add_tie_points(ctx.header_of(kTies).seq, *t);
    if (const auto r = ctx.get(kRegistration)) traj_.add_registration(ctx.header_of(kRegistration).seq, *r);
    emit_ready(ctx, false);
  }

  void flush(Context& ctx) override {
    emit_ready(ctx, true);
    for (const auto& f : traj_.recompose_all())
      if (const auto h = all_headers_.find(f.seq); h != all_headers_.end())
        ctx.emit(kFinalPose, pose(f), h->second);
    ctx.emit(kSfmPoints, traj_.sfm_points());
    ctx.emit(kDepthPoints, traj_.depth_points());
  }

 private:
  static PoseStamped pose(const mapping::TrajectorySample& s) {
    PoseStamped p;
    p.T_world_camera = s.T_world_camera;
    p.stamp_s = s.stamp_s;
    p.status = s.source;
    return p;
  }

  void emit_ready(Context& ctx, bool flush) {
    for (const auto& s : traj_.take_ready(flush)) {
      Header h = headers_.at(s.seq);
      headers_.erase(s.seq);
      ctx.emit(kPose, pose(s), std::move(h));
    }
  }

  mapping::TrajectoryBuilder traj_;
  std::map<std::uint64_t, Header> headers_, all_headers_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TrajectoryNode, "trajectory")
