// icp: depth camera tracking giving the depth-based camera trajectory (section 3.4.1 of
// the enhanced-mapping method: eq. 1 back-projection, eq. 2 transform into the
// reference frame). Fast projective point-to-plane ICP on a depth pyramid (default) or
// PCL's GICP on voxel-downsampled clouds, against the previous frame, a keyframe, or a
// model: depth and normals ray-cast from a sparse TSDF the node fuses itself
// (KinectFusion frame-to-model; mapping::DepthTracker). Every alignment is validated;
// rejected ones fall back (model -> frame-to-frame -> constant velocity), each use is a
// counted warning, and when there was any, the totals are one more at end of stream.
//
// Inputs:  frame    RgbdFrame     depth [m] + depth intrinsics (+ ground truth for anchoring)
// Outputs: pose     PoseStamped   T_world_camera of every frame (depth camera); valid=false when
//                                 every alignment was rejected (the pose is then the prediction);
//                                 status names the fallback used
//          relative RelativePose  metric T_prev_cur between consecutive frames (ref_seq = prev)
// Params:  method            string  projective   projective | gicp (frame / keyframe only)
//          reference         string  keyframe     frame | keyframe | model (frame-to-model)
//          anchor            string  first        first (first frame = world) | ground_truth
//          levels            int     3            pyramid levels
//          iterations        list    [4, 6, 10]   per level, finest first
//          finest_stride     int     2            source pixel stride at full resolution
//          min_depth_m       double  0.2 [m];  max_depth_m double 6.0 [m]
//          max_distance_m    double  0.08 [m]     association gate at full resolution (x2 per level)
//          min_normal_cos    double  0.7
//          kernel            string  huber        huber | tukey | none;  kernel_m double 0.01 [m]
//          constant_velocity bool    true         predict with the last motion
//          fallback_to_frame bool    true         a rejected model / keyframe alignment tries
//                                                 frame-to-frame before the prediction
//          min_inlier_share  double  0.3;  max_rms_m double 0.02 [m];
//          max_correction_m  double  0.1 [m]; max_correction_deg double 10 [deg]
//                                                 validation: beyond any, the alignment is rejected
//          min_condition     double  1e-6         smallest / largest eigenvalue of the normal equations
//          model_voxel_m     double  0.01 [m]; model_truncation_m double 0.04 [m];
//          model_depth_max_m double  4.0 [m]; model_max_weight double 64;
//          model_min_coverage double 0.3          ray-cast hits / valid frame pixels, else fallback
//          keyframe_translation_m double 0.10 [m]; keyframe_rotation_deg double 5 [deg];
//          keyframe_min_inlier_share double 0.6    new keyframe when any is exceeded
//          gicp_voxel_m      double  0.03 [m]; gicp_max_correspondence_m double 0.1 [m];
//          gicp_iterations   int 30; gicp_fast_search bool true (own kd-tree, no FLANN/OpenMP)
// Threading: stateful (the reference / model), one instance; the TSDF fusion and ray-cast
// run on TBB inside (results independent of the thread count).
//
//   icp:
//     type: icp
//     inputs: { frame: camera.frame }
//     params: { reference: model, anchor: ground_truth }
#include <cmath>
#include <memory>
#include <optional>

#include "icp/algo/depth_tracker.hpp"
#ifdef RGBDFLOW_HAVE_PCL
#include "icp/algo/pcl_registration.hpp"
#endif
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class IcpNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame (depth in metres)"};
  static constexpr Output<PoseStamped> kPose{"pose", "T_world_camera of the depth camera"};
  static constexpr Output<RelativePose> kRelative{"relative", "metric T_prev_cur"};

  static void describe(NodeSpec& s) {
    s.doc(
        "Depth camera tracking: projective point-to-plane ICP (or PCL GICP) against the previous frame, a "
        "keyframe or a ray-cast TSDF model -> depth camera trajectory.");
    s.input(kFrame).output(kPose).output(kRelative);
    s.param("method", "projective", "alignment method").choices({"projective", "gicp"});
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      const bool gicp = p.get<std::string>("method") == "gicp";
#ifndef RGBDFLOW_HAVE_PCL
      if (gicp) e.error("method", "'gicp' needs PCL, which this build was configured without");
#endif
      if (gicp && p.get<std::string>("reference") == "model")
        e.error("method", "'gicp' works with reference frame or keyframe, not model");
    });
    s.param("reference", "keyframe",
            "align to the previous frame, a sliding keyframe or the fused TSDF model (frame-to-model)")
        .choices({"frame", "keyframe", "model"});
    s.param("anchor", "first", "world frame: the first frame, or the first frame's ground truth")
        .choices({"first", "ground_truth"});
    s.param("levels", 3, "pyramid levels").range(1, 6);
    s.param("iterations", std::vector<double>{4, 6, 10}, "Gauss-Newton iterations per level, finest first");
    s.param("finest_stride", 2, "source pixel stride at full resolution").range(1, 8);
    s.param("min_depth_m", 0.2, "closer depth is ignored").range(0, 100).unit("m");
    s.param("max_depth_m", 6.0, "farther depth is ignored").range(0.1, 100).unit("m");
    s.param("max_distance_m", 0.08, "association gate at full resolution (x2 per coarser level)")
        .range(1e-4, 10)
        .unit("m");
    s.param("min_normal_cos", 0.7, "minimum cosine between associated normals").range(-1, 1);
    s.param("kernel", "huber", "robust kernel").choices({"huber", "tukey", "none"});
    s.param("kernel_m", 0.01, "Huber delta / Tukey c").range(1e-5, 1).unit("m");
    s.param("constant_velocity", true, "predict the motion with the last one");
    s.param("fallback_to_frame", true, "a rejected model / keyframe alignment tries frame-to-frame first");
    s.param("min_inlier_share", 0.3, "an alignment with fewer associations is rejected").range(0, 1);
    s.param("max_rms_m", 0.02, "an alignment with a larger RMS residual is rejected")
        .range(1e-5, 10)
        .unit("m");
    s.param("max_correction_m", 0.10, "an alignment farther from the prediction is rejected")
        .range(1e-4, 100)
        .unit("m");
    s.param("max_correction_deg", 10.0, "an alignment turning farther from the prediction is rejected")
        .range(0.01, 180)
        .unit("deg");
    s.param("min_condition", 1e-6, "smallest / largest eigenvalue of the normal equations, else rejected")
        .range(0, 1);
    s.param("model_voxel_m", 0.01, "TSDF voxel of the tracking model").range(1e-3, 1).unit("m");
    s.param("model_truncation_m", 0.04, "TSDF truncation of the tracking model").range(1e-3, 10).unit("m");
    s.param("model_depth_max_m", 4.0, "depth fused into and ray-cast from the model up to")
        .range(0.1, 100)
        .unit("m");
    s.param("model_max_weight", 64.0, "running-average weight cap of the model").range(1, 1e6);
    s.param("model_min_coverage", 0.3, "ray-cast hits / valid frame pixels below this: fall back")
        .range(0, 1);
    s.param("keyframe_translation_m", 0.10, "new keyframe beyond this translation").range(0, 100).unit("m");
    s.param("keyframe_rotation_deg", 5.0, "new keyframe beyond this rotation").range(0, 180).unit("deg");
    s.param("keyframe_min_inlier_share", 0.6, "new keyframe when the inlier share drops below").range(0, 1);
    s.param("gicp_voxel_m", 0.03, "GICP voxel downsampling").range(0.001, 1).unit("m");
    s.param("gicp_max_correspondence_m", 0.1, "GICP correspondence gate").range(0.001, 10).unit("m");
    s.param("gicp_iterations", 30, "GICP iterations").range(1, 1000);
    s.param("gicp_fast_search", true, "own kd-tree instead of FLANN (avoids Debian's per-query OpenMP cost)");
  }

  explicit IcpNode(const NodeConfig& c) {
    const Params& p = c.params;
    const bool gicp = p.get<std::string>("method") == "gicp";  // PCL and reference: static check
    mapping::TrackerOptions o;
    const std::string ref = p.get<std::string>("reference");
    o.reference = ref == "frame"      ? mapping::TrackReference::kFrame
                  : ref == "keyframe" ? mapping::TrackReference::kKeyframe
                                      : mapping::TrackReference::kModel;
    anchor_gt_ = p.get<std::string>("anchor") == "ground_truth";
    mapping::IcpOptions& icp = o.icp;
    icp.levels = gicp ? 1 : p.get<int>("levels");
    icp.iterations.clear();
    for (double v : p.get<std::vector<double>>("iterations")) icp.iterations.push_back(static_cast<int>(v));
    icp.finest_stride = p.get<int>("finest_stride");
    icp.min_depth_m = p.get<double>("min_depth_m");
    icp.max_depth_m = p.get<double>("max_depth_m");
    icp.max_distance_m = p.get<double>("max_distance_m");
    icp.min_normal_cos = p.get<double>("min_normal_cos");
    const std::string k = p.get<std::string>("kernel");
    icp.kernel = k == "huber"   ? mapping::RobustKernel::kHuber
                 : k == "tukey" ? mapping::RobustKernel::kTukey
                                : mapping::RobustKernel::kNone;
    icp.kernel_m = p.get<double>("kernel_m");
    icp.min_condition = p.get<double>("min_condition");
    o.constant_velocity = p.get<bool>("constant_velocity");
    o.fallback_to_frame = p.get<bool>("fallback_to_frame");
    o.min_inlier_share = p.get<double>("min_inlier_share");
    o.max_rms_m = p.get<double>("max_rms_m");
    o.max_correction_m = p.get<double>("max_correction_m");
    o.max_correction_rad = p.get<double>("max_correction_deg") * M_PI / 180.0;
    o.model_voxel_m = p.get<double>("model_voxel_m");
    o.model_truncation_m = p.get<double>("model_truncation_m");
    o.model_depth_max_m = p.get<double>("model_depth_max_m");
    o.model_max_weight = static_cast<float>(p.get<double>("model_max_weight"));
    o.model_min_coverage = p.get<double>("model_min_coverage");
    o.keyframe_translation_m = p.get<double>("keyframe_translation_m");
    o.keyframe_rotation_rad = p.get<double>("keyframe_rotation_deg") * M_PI / 180.0;
    o.keyframe_min_inlier_share = p.get<double>("keyframe_min_inlier_share");
#ifdef RGBDFLOW_HAVE_PCL
    if (gicp) {
      mapping::PclRegistrationOptions pcl;
      pcl.voxel_m = p.get<double>("gicp_voxel_m");
      pcl.max_correspondence_m = p.get<double>("gicp_max_correspondence_m");
      pcl.max_iterations = p.get<int>("gicp_iterations");
      pcl.fast_search = p.get<bool>("gicp_fast_search");
      o.align = [pcl](const mapping::DepthPyramid& cur, const mapping::DepthPyramid& ref,
                      const Eigen::Isometry3d& guess) {
        const auto& s = cur.levels[0];
        const auto& t = ref.levels[0];
        const auto r = mapping::pcl_register({&s.vertices, nullptr}, {&t.vertices, nullptr}, guess, pcl);
        mapping::IcpResult out;
        out.valid = r.valid;
        out.status = r.status;
        out.T_ref_cur = r.valid ? r.T_target_source : guess;
        out.inliers = r.source_points;
        out.inlier_share = 1.0;  // GICP reports no association share
        out.rms_m = std::sqrt(std::max(0.0, r.fitness));
        out.iterations = 1;
        return out;
      };
      // GICP's fitness is a mean squared point distance, not a point-to-plane RMS.
      o.max_rms_m = std::max(o.max_rms_m, pcl.max_correspondence_m);
    }
#endif
    tracker_ = std::make_unique<mapping::DepthTracker>(o);
  }

  void process(Context& ctx) override {
    const auto f = ctx.get(kFrame);
    const Header& h = ctx.header_of(kFrame);
    const PinholeCamera& cam = f->depth_camera;
    const mapping::DepthIntrinsics k{cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy};
    Eigen::Isometry3d T_world_first = Eigen::Isometry3d::Identity();
    if (!started_) {
      if (anchor_gt_ && f->T_world_camera_gt) T_world_first = *f->T_world_camera_gt;
      if (anchor_gt_ && !f->T_world_camera_gt)
        ctx.warn("icp: anchor ground_truth but the first frame has none");
    }
    const mapping::TrackResult r = tracker_->track(f->depth, k, T_world_first);
    PoseStamped pose;
    pose.stamp_s = f->stamp_s;
    pose.T_world_camera = r.T_world_camera;
    pose.valid = r.valid;
    RelativePose rel;
    rel.cur_seq = h.seq;
    if (!started_) {
      rel.ref_seq = h.seq;
      rel.valid = false;
      rel.status = "first frame";
      started_ = true;
    } else {
      rel.ref_seq = prev_seq_;
      rel.T_ref_cur = r.T_prev_cur;
      rel.valid = r.valid;
      rel.status = r.valid ? "ok" : r.status;
      rel.inliers = r.icp.inliers;
      rel.residual = r.icp.rms_m;
      if (r.status != "ok") {
        pose.status = "frame " + std::to_string(h.seq) + ": " + r.status;
        ctx.warn("icp: " + pose.status);
      }
    }
    prev_seq_ = h.seq;
    ctx.emit(kPose, std::move(pose));
    ctx.emit(kRelative, std::move(rel));
  }

  void flush(Context& ctx) override {
    const auto& n = tracker_->counts();
    if (started_ && n.fallback_frame + n.fallback_velocity > 0)
      ctx.warn("icp: tracking summary (reference " +
               std::string(mapping::track_reference_name(tracker_->options().reference)) +
               "): " + tracker_->counts().summary());
  }

 private:
  std::unique_ptr<mapping::DepthTracker> tracker_;
  bool anchor_gt_ = false, started_ = false;
  std::uint64_t prev_seq_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::IcpNode, "icp")
