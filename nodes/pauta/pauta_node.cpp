// pauta: global scale between the SFM points and the metric depth points from random
// point-pair distance ratios and the iterative Pauta (3-sigma) rule, eqs. 3-5 of the
// enhanced-mapping method (section 3.4.2).
//
// Inputs:  tie_points TiePoints    triangulation.tie_points (depth: camera frame of ref_seq)
//          pose       PoseStamped  icp.pose, optional: puts each pair's depth points into the
//                                  depth world frame (eq. 2) so that many pairs accumulate
// Outputs: scale      ScaleEstimate  one per tie-point message (estimate over the window)
//          tie_points TiePoints      the window's points: depth in "world", sfm in the chain's
//                                    SFM frame (what besl registers), same header as `scale`
// Params:  window        int    0      keyframe pairs accumulated (0 = all of the SFM chain)
//          num_ratios    int    8000   random point pairs (eq. 3)
//          seed          int    1      pair sampling seed
//          per_axis      bool   false  eq. 5: Sx, Sy, Sz instead of one scale
//          sigma_factor  double 3.0    Pauta rule k (eq. 4)
//          reject_points bool   true   drop inconsistent tie points before the final pass
//          max_relative_sigma double 0.1  failure when sigma / scale exceeds it
//          use_pose      bool   true   wait for the pose of each ref keyframe and accumulate in
//                                      the world frame; false: depth stays in the camera frame
//                                      (only meaningful with window: 1)
// Threading: stateful (window), one instance. Use `align: any` (tie points come only for
// keyframe pairs, poses for every frame); messages waiting for their pose are held.
// A new SFM chain (TiePoints::sfm_frame changes) starts a new window: scales of
// different chains are unrelated.
//
//   pauta:
//     type: pauta
//     align: any
//     inputs: { tie_points: tri.tie_points, pose: icp.pose }
//     params: { window: 0, num_ratios: 8000 }
#include <deque>
#include <memory>

#include "pauta/algo/pauta.hpp"
#include "pauta/algo/tie_window.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow/types/sfm.hpp"

namespace rgbdflow {

class PautaNode : public Node {
 public:
  static constexpr Input<TiePoints> kTies{"tie_points", "SFM points paired with depth points"};
  static constexpr Input<PoseStamped> kPose{"pose", "depth trajectory (T_world_camera) to accumulate pairs",
                                            true};
  static constexpr Output<ScaleEstimate> kScale{"scale", "global scale over the window"};
  static constexpr Output<TiePoints> kWindow{"tie_points",
                                             "the window's tie points, depth in the world frame"};

  static void describe(NodeSpec& s) {
    s.doc("Global SFM-to-depth scale from point-pair distance ratios + iterative 3-sigma rule (eqs. 3-5).");
    s.input(kTies).input(kPose).output(kScale).output(kWindow);
    s.param("window", 0, "keyframe pairs accumulated (0 = the whole SFM chain)").min(0);
    s.param("num_ratios", 8000, "random point pairs drawn (eq. 3)").range(10, 10000000);
    s.param("seed", 1, "pair sampling seed").min(0);
    s.param("per_axis", false, "eq. 5: one scale per axis (assumes SFM and depth axes coincide)");
    s.param("sigma_factor", 3.0, "Pauta rule: reject |S - median| > k sigma (eq. 4)").range(0.5, 10);
    s.param("reject_points", true, "drop tie points whose ratios disagree before the final pass");
    s.param("max_relative_sigma", 0.1, "failure when sigma / scale of the inliers exceeds it").range(0, 10);
    s.param("use_pose", true,
            "accumulate in the world frame of the pose input (false: camera frame, window 1)");
  }

  explicit PautaNode(const NodeConfig& c)
      : window_(c.params.get<int>("window")), use_pose_(c.params.get<bool>("use_pose")) {
    const Params& p = c.params;
    opt_.num_ratios = p.get<int>("num_ratios");
    opt_.seed = static_cast<std::uint64_t>(p.get<std::int64_t>("seed"));
    opt_.per_axis = p.get<bool>("per_axis");
    opt_.sigma_factor = p.get<double>("sigma_factor");
    opt_.reject_points = p.get<bool>("reject_points");
    opt_.max_relative_sigma = p.get<double>("max_relative_sigma");
  }

  void process(Context& ctx) override {
    if (const auto pose = ctx.get(kPose)) {
      if (pose->valid) poses_.add(ctx.header_of(kPose).seq, pose->T_world_camera);
    }
    if (const auto ties = ctx.get(kTies)) pending_.push_back({ctx.header_of(kTies), ties});
    // Without poses the depth points stay in their camera frames: only a window of one
    // pair is then meaningful (warned once).
    while (!pending_.empty()) {
      const Pending& p = pending_.front();
      std::optional<Eigen::Isometry3d> T_world_ref;
      if (p.ties->depth_frame == "world") {
        T_world_ref = Eigen::Isometry3d::Identity();
      } else if (poses_.find(p.ties->ref_seq)) {
        T_world_ref = poses_.find(p.ties->ref_seq);
      } else if (!use_pose_) {
        if (window_ != 1 && !warned_) {
          ctx.warn(
              "pauta: use_pose is false; accumulating depth points of different camera frames is wrong, "
              "set window: 1");
          warned_ = true;
        }
        T_world_ref = Eigen::Isometry3d::Identity();
      } else if (poses_.empty() || poses_.last_seq() < p.ties->ref_seq) {
        break;  // its pose has not arrived yet
      } else {
        ctx.warn("pauta: no valid depth pose for keyframe " + std::to_string(p.ties->ref_seq) +
                 ", pair skipped");
        pending_.pop_front();
        continue;
      }
      estimate(ctx, p, *T_world_ref);
      pending_.pop_front();
    }
  }

  void flush(Context& ctx) override {
    // End of stream: poses that never came will not come; estimate with what is there.
    while (!pending_.empty()) {
      ctx.warn("pauta: keyframe " + std::to_string(pending_.front().ties->ref_seq) +
               " has no depth pose, skipped");
      pending_.pop_front();
    }
  }

 private:
  struct Pending {
    Header header;
    std::shared_ptr<const TiePoints> ties;
  };

  void estimate(Context& ctx, const Pending& p, const Eigen::Isometry3d& T_world_ref) {
    if (p.ties->sfm_frame != chain_) {  // a new SFM chain: scales are unrelated
      chain_ = p.ties->sfm_frame;
      window_points_ = mapping::TieWindow(window_);
    }
    window_points_.add({p.ties->cur_seq, p.ties->sfm, mapping::transform_points(T_world_ref, p.ties->depth)});
    auto out = std::make_shared<TiePoints>();
    out->sfm_frame = chain_;
    out->depth_frame = "world";
    out->ref_seq = p.ties->ref_seq;
    out->cur_seq = p.ties->cur_seq;
    out->T_sfm_cur = p.ties->T_sfm_cur;
    window_points_.gather(out->sfm, out->depth);
    const mapping::PautaResult r = mapping::estimate_scale(out->sfm, out->depth, opt_);
    ScaleEstimate s;
    s.scale = r.scale;
    s.scale_xyz = r.scale_xyz;
    s.per_axis = opt_.per_axis;
    s.valid = r.valid;
    s.status = r.status + " (" + std::to_string(r.points_kept) + " of " + std::to_string(r.points_in) +
               " tie points over " + std::to_string(window_points_.batches()) + " pairs)";
    s.ratios_used = r.isotropic.ratios;
    s.inliers = r.isotropic.inliers;
    s.sigma = r.isotropic.sigma;
    s.iterations = r.isotropic.iterations;
    ctx.emit(kScale, std::move(s), p.header);
    ctx.emit(kWindow, std::shared_ptr<const TiePoints>(std::move(out)), p.header);
  }

  int window_;
  bool use_pose_;
  mapping::PautaOptions opt_;
  mapping::PoseBook poses_;
  mapping::TieWindow window_points_;
  std::string chain_;
  std::deque<Pending> pending_;
  bool warned_ = false;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PautaNode, "pauta")
