// trajectory: the absolute camera trajectory for every frame by eq. 11 of the
// enhanced-mapping method (section 3.4.4): each keyframe's SFM pose, scaled (pauta,
// eqs. 3-5) and registered into the depth world frame (besl, eqs. 6-7), then the ICP
// motion from that keyframe to each following frame, corrected towards the next
// keyframe's SFM pose (between_keyframes: bracket). Also assembles the output clouds.
//
// Inputs:  pose         PoseStamped   icp.pose (every frame; depth camera, depth world frame)
//          tie_points   TiePoints     triangulation.tie_points, optional (keyframe SFM poses,
//                                     SFM points without depth partner)
//          registration Registration  besl.registration, optional (same seq as its tie points):
//                                     scaled SFM -> the chain's metric frame (colour camera of
//                                     its first keyframe), placed in the world by that
//                                     keyframe's depth pose
//          frame        RgbdFrame     optional: depth cloud and the colour-depth extrinsics
// Outputs: pose         PoseStamped   T_world_camera (depth camera) of every frame, in seq order
//          final_pose   PoseStamped   at end of stream: every frame again, composed with the
//                                     final registration of its chain (the streaming `pose`
//                                     keeps the registration current when the frame left)
//          sfm_points   PointCloud    at end of stream: scaled, registered SFM points beyond the
//                                     depth range, world frame
//          depth_points PointCloud    at end of stream: depth points of all frames placed with
//                                     the absolute poses, voxel-averaged, coloured
// Params:  mode           string sfm   sfm (eq. 11) | icp (the depth trajectory unchanged)
//          between_keyframes string bracket  bracket: the ICP motion from keyframe k, corrected
//                                     in proportion to time by the discrepancy between the ICP
//                                     and SFM motions k -> k' (the next registered keyframe);
//                                     forward: eq. 11 as written (ICP drift since k remains)
//          max_lag_frames int    30    a frame waits at most this long for a registered keyframe
//          cloud_voxel_m  double 0.02  [m] voxel of the output clouds
//          depth_stride   int    4     pixel stride of the depth cloud
//          depth_max_m    double 10.0  [m] farther depth is not put in the cloud
// Threading: stateful, one instance. Use `align: any`: the inputs arrive at different rates.
// The SFM frame of a chain is the colour camera of its first keyframe (triangulation README):
// its ref keyframe gets the identity SFM pose.
//
//   trajectory:
//     type: trajectory
//     align: any
//     inputs: { pose: icp.pose, tie_points: tri.tie_points, registration: besl.registration,
//               frame: camera.frame }
#include <map>
#include <memory>
#include <set>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "trajectory/algo/absolute_trajectory.hpp"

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
    s.doc("Absolute camera trajectory for every frame (eq. 11) and the SFM / depth point clouds.");
    s.input(kDepthPose).input(kTies).input(kRegistration).input(kFrame);
    s.output(kPose).output(kFinalPose).output(kSfmPoints).output(kDepthPoints);
    s.param("mode", "sfm", "sfm: eq. 11; icp: the depth trajectory unchanged").choices({"sfm", "icp"});
    s.param("between_keyframes", "bracket",
            "frames between keyframes: bracket (ICP motion corrected towards the next keyframe) | forward "
            "(eq. 11 as written: ICP motion from the preceding keyframe)")
        .choices({"bracket", "forward"});
    s.param("max_lag_frames", 30, "a frame waits at most this many frames for a registered keyframe").min(0);
    s.param("cloud_voxel_m", 0.02, "voxel of the output clouds").range(1e-4, 10).unit("m");
    s.param("depth_stride", 4, "pixel stride of the depth cloud").range(1, 64);
    s.param("depth_max_m", 10.0, "farther depth is not put in the depth cloud").range(0.1, 100).unit("m");
  }

  explicit TrajectoryNode(const NodeConfig& c)
      : traj_(options(c)),
        sfm_cloud_(c.params.get<double>("cloud_voxel_m")),
        depth_cloud_(c.params.get<double>("cloud_voxel_m")),
        stride_(c.params.get<int>("depth_stride")),
        depth_max_m_(c.params.get<double>("depth_max_m")) {}

  void process(Context& ctx) override {
    if (const auto f = ctx.get(kFrame)) {
      traj_.set_camera_offset(f->T_color_depth);  // SFM tracks the colour camera
      T_color_depth_ = f->T_color_depth;
      const std::uint64_t seq = ctx.header_of(kFrame).seq;
      if (const auto done = emitted_.find(seq); done != emitted_.end())
        add_depth(*f, done->second);  // its pose left already
      else
        frames_[seq] = f;
    }
    if (const auto p = ctx.get(kDepthPose)) {
      const Header& h = ctx.header_of(kDepthPose);
      traj_.add_depth_pose(h.seq, p->stamp_s, p->T_world_camera);
      headers_[h.seq] = h;
      all_headers_[h.seq] = h;
    }
    if (const auto t = ctx.get(kTies)) {
      const std::uint64_t seq = ctx.header_of(kTies).seq;
      // The chain's origin keyframe is the colour camera of its first keyframe.
      if (chains_.insert(t->sfm_frame).second) {
        origin_[t->sfm_frame] = t->ref_seq;
        if (!traj_.has_keyframe(t->ref_seq))
          traj_.add_keyframe(t->ref_seq, Eigen::Isometry3d::Identity(), t->sfm_frame);
      }
      traj_.add_keyframe(t->cur_seq, t->T_sfm_cur, t->sfm_frame);
      chain_of_[seq] = t->sfm_frame;
      auto& far = far_points_[t->sfm_frame];
      far.insert(far.end(), t->sfm_only.begin(), t->sfm_only.end());
    }
    if (const auto r = ctx.get(kRegistration)) pending_reg_[ctx.header_of(kRegistration).seq] = r;
    for (auto it = pending_reg_.begin(); it != pending_reg_.end();) {
      const auto chain = chain_of_.find(it->first);
      if (chain == chain_of_.end()) {
        ++it;  // its tie points have not arrived yet
        continue;
      }
      // besl registers into the chain's metric frame (colour camera of its first keyframe);
      // the world pose of that keyframe comes from the depth trajectory.
      const auto origin_pose = traj_.depth_pose(origin_.at(chain->second));
      if (!origin_pose) {
        ++it;  // the origin's depth pose has not arrived yet
        continue;
      }
      if (it->second->valid) {
        mapping::SfmToWorld s;
        s.T_world_sfm = *origin_pose * T_color_depth_.inverse() * it->second->T_depth_sfm;
        s.scale_xyz = Eigen::Vector3d::Constant(it->second->scale);
        traj_.set_registration(it->first, chain->second, s);
      }
      it = pending_reg_.erase(it);
    }
    emit_ready(ctx, false);
  }

  void flush(Context& ctx) override {
    emit_ready(ctx, true);
    for (const auto& f : traj_.recompose_all()) {
      PoseStamped p;
      p.T_world_camera = f.T_world_camera;
      p.stamp_s = f.stamp_s;
      p.status = f.source;
      const auto h = all_headers_.find(f.seq);
      if (h != all_headers_.end()) ctx.emit(kFinalPose, std::move(p), h->second);
    }
    PointCloud sfm;
    for (const auto& [chain, pts] : far_points_) {
      const mapping::SfmToWorld* s = traj_.registration(chain);
      if (!s) continue;
      for (const auto& p : pts) sfm_cloud_.add(s->point(p));
    }
    sfm_cloud_.points(sfm.points, sfm.colors);
    sfm.colors.clear();
    ctx.emit(kSfmPoints, std::move(sfm));
    PointCloud depth;
    depth_cloud_.points(depth.points, depth.colors);
    ctx.emit(kDepthPoints, std::move(depth));
  }

 private:
  static mapping::TrajectoryOptions options(const NodeConfig& c) {
    mapping::TrajectoryOptions o;
    o.mode = c.params.get<std::string>("mode") == "icp" ? mapping::TrajectoryOptions::Mode::kIcp
                                                        : mapping::TrajectoryOptions::Mode::kSfm;
    o.max_lag_frames = c.params.get<int>("max_lag_frames");
    o.between = c.params.get<std::string>("between_keyframes") == "forward"
                    ? mapping::TrajectoryOptions::Between::kForward
                    : mapping::TrajectoryOptions::Between::kBracket;
    return o;
  }

  void emit_ready(Context& ctx, bool flush) {
    for (const auto& s : traj_.take_ready(flush)) {
      PoseStamped p;
      p.T_world_camera = s.T_world_camera;
      p.stamp_s = s.stamp_s;
      p.status = s.source;
      if (const auto f = frames_.find(s.seq); f != frames_.end()) {
        add_depth(*f->second, s.T_world_camera);
        frames_.erase(frames_.begin(), std::next(f));
      }
      emitted_[s.seq] = s.T_world_camera;
      Header h = headers_.at(s.seq);
      headers_.erase(s.seq);
      ctx.emit(kPose, std::move(p), std::move(h));
    }
  }

  // Eq. 1 back-projection of a subsampled depth image, eq. 2 into the world.
  void add_depth(const RgbdFrame& f, const Eigen::Isometry3d& T_world_camera) {
    if (f.depth.empty() || f.depth.type() != CV_32FC1) return;
    const bool has_colour = !f.color.empty() && f.color.type() == CV_8UC3;
    for (int v = 0; v < f.depth.rows; v += stride_) {
      const float* row = f.depth.ptr<float>(v);
      for (int u = 0; u < f.depth.cols; u += stride_) {
        const double z = row[u];
        if (!(z > 0) || z > depth_max_m_) continue;
        const Eigen::Vector3d p = f.depth_camera.back_project(u, v, z);
        std::array<std::uint8_t, 3> rgb{128, 128, 128};
        if (has_colour) {
          const Eigen::Vector3d pc = f.T_color_depth * p;
          if (pc.z() > 0) {
            const Eigen::Vector2d px = f.color_camera.project(pc);
            const int cu = static_cast<int>(std::lround(px.x())), cv = static_cast<int>(std::lround(px.y()));
            if (cu >= 0 && cv >= 0 && cu < f.color.cols && cv < f.color.rows) {
              const cv::Vec3b bgr = f.color.at<cv::Vec3b>(cv, cu);
              rgb = {bgr[2], bgr[1], bgr[0]};
            }
          }
        }
        depth_cloud_.add(T_world_camera * p, &rgb);
      }
    }
  }

  mapping::AbsoluteTrajectory traj_;
  mapping::VoxelCloud sfm_cloud_, depth_cloud_;
  int stride_;
  double depth_max_m_;
  std::map<std::uint64_t, Eigen::Isometry3d> emitted_;
  std::map<std::string, std::uint64_t> origin_;  ///< chain -> its first keyframe
  Eigen::Isometry3d T_color_depth_ = Eigen::Isometry3d::Identity();
  std::map<std::uint64_t, std::shared_ptr<const RgbdFrame>> frames_;
  std::map<std::uint64_t, Header> headers_, all_headers_;
  std::map<std::uint64_t, std::string> chain_of_;
  std::map<std::uint64_t, std::shared_ptr<const Registration>> pending_reg_;
  std::map<std::string, std::vector<Eigen::Vector3d>> far_points_;
  std::set<std::string> chains_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TrajectoryNode, "trajectory")
