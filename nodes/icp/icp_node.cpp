// icp: depth frame alignment giving the depth-based camera trajectory (section 3.4.1 of
// the enhanced-mapping method: eq. 1 back-projection, eq. 2 transform into the
// reference frame). Fast projective point-to-plane ICP on a depth pyramid (default) or
// PCL's GICP on voxel-downsampled clouds; frame-to-frame or frame-to-keyframe (model).
//
// Inputs:  frame    RgbdFrame     depth [m] + depth intrinsics (+ ground truth for anchoring)
// Outputs: pose     PoseStamped   T_world_camera of every frame (depth camera); valid=false when
//                                 the alignment failed (the pose is then the motion prediction)
//          relative RelativePose  metric T_prev_cur between consecutive frames (ref_seq = prev)
// Params:  method            string  projective   projective | gicp
//          reference         string  keyframe     frame (frame-to-frame) | keyframe (frame-to-model)
//          anchor            string  first        first (first frame = world) | ground_truth
//          levels            int     3            pyramid levels
//          iterations        list    [4, 6, 10]   per level, finest first
//          finest_stride     int     2            source pixel stride at full resolution
//          min_depth_m       double  0.2 [m];  max_depth_m double 6.0 [m]
//          max_distance_m    double  0.08 [m]     association gate at full resolution (x2 per level)
//          min_normal_cos    double  0.7
//          kernel            string  huber        huber | tukey | none;  kernel_m double 0.01 [m]
//          constant_velocity bool    true         predict with the last motion
//          keyframe_translation_m double 0.10 [m]; keyframe_rotation_deg double 5 [deg];
//          keyframe_min_inlier_share double 0.6    new keyframe when any is exceeded
//          gicp_voxel_m      double  0.03 [m]; gicp_max_correspondence_m double 0.1 [m];
//          gicp_iterations   int 30; gicp_fast_search bool true (own kd-tree, no FLANN/OpenMP)
// Threading: stateful (the reference frame), one instance, single-threaded.
//
//   icp:
//     type: icp
//     inputs: { frame: camera.frame }
//     params: { method: projective, reference: keyframe, anchor: ground_truth }
#include <cmath>
#include <memory>
#include <optional>

#include "icp/algo/projective_icp.hpp"
#ifdef RGBDFLOW_HAVE_PCL
#include "icp/algo/pcl_registration.hpp"
#endif
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow {

class IcpNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame (depth in metres)"};
  static constexpr Output<PoseStamped> kPose{"pose", "T_world_camera of the depth camera"};
  static constexpr Output<RelativePose> kRelative{"relative", "metric T_prev_cur"};

  static void describe(NodeSpec& s) {
    s.doc("Depth frame alignment: projective point-to-plane ICP (or PCL GICP) -> depth camera trajectory.");
    s.input(kFrame).output(kPose).output(kRelative);
    s.param("method", "projective", "alignment method").choices({"projective", "gicp"});
#ifndef RGBDFLOW_HAVE_PCL
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      if (p.get<std::string>("method") == "gicp")
        e.error("method", "'gicp' needs PCL, which this build was configured without");
    });
#endif
    s.param("reference", "keyframe", "align to the previous frame or to a sliding keyframe")
        .choices({"frame", "keyframe"});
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
    gicp_ = p.get<std::string>("method") == "gicp";
    keyframe_mode_ = p.get<std::string>("reference") == "keyframe";
    anchor_gt_ = p.get<std::string>("anchor") == "ground_truth";
    opt_.levels = gicp_ ? 1 : p.get<int>("levels");
    opt_.iterations.clear();
    for (double v : p.get<std::vector<double>>("iterations")) opt_.iterations.push_back(static_cast<int>(v));
    opt_.finest_stride = p.get<int>("finest_stride");
    opt_.min_depth_m = p.get<double>("min_depth_m");
    opt_.max_depth_m = p.get<double>("max_depth_m");
    opt_.max_distance_m = p.get<double>("max_distance_m");
    opt_.min_normal_cos = p.get<double>("min_normal_cos");
    const std::string k = p.get<std::string>("kernel");
    opt_.kernel = k == "huber"   ? mapping::RobustKernel::kHuber
                  : k == "tukey" ? mapping::RobustKernel::kTukey
                                 : mapping::RobustKernel::kNone;
    opt_.kernel_m = p.get<double>("kernel_m");
    constant_velocity_ = p.get<bool>("constant_velocity");
    kf_translation_m_ = p.get<double>("keyframe_translation_m");
    kf_rotation_rad_ = p.get<double>("keyframe_rotation_deg") * M_PI / 180.0;
    kf_min_share_ = p.get<double>("keyframe_min_inlier_share");
#ifdef RGBDFLOW_HAVE_PCL
    pcl_.voxel_m = p.get<double>("gicp_voxel_m");
    pcl_.max_correspondence_m = p.get<double>("gicp_max_correspondence_m");
    pcl_.max_iterations = p.get<int>("gicp_iterations");
    pcl_.fast_search = p.get<bool>("gicp_fast_search");
#endif
  }

  void process(Context& ctx) override {
    const auto f = ctx.get(kFrame);
    const Header& h = ctx.header_of(kFrame);
    const PinholeCamera& cam = f->depth_camera;
    const mapping::DepthIntrinsics k{cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy};
    mapping::build_pyramid(f->depth, k, opt_, cur_);  // reuses the buffers of a previous frame
    PoseStamped pose;
    pose.stamp_s = f->stamp_s;
    RelativePose rel;
    rel.cur_seq = h.seq;
    if (!have_ref_) {
      T_world_ref_ =
          anchor_gt_ && f->T_world_camera_gt ? *f->T_world_camera_gt : Eigen::Isometry3d::Identity();
      if (anchor_gt_ && !f->T_world_camera_gt)
        ctx.warn("icp: anchor ground_truth but the first frame has none");
      T_world_prev_ = T_world_ref_;
      pose.T_world_camera = T_world_ref_;
      rel.ref_seq = h.seq;
      rel.valid = false;
      rel.status = "first frame";
      std::swap(ref_, cur_);
      have_ref_ = true;
    } else {
      const Eigen::Isometry3d predicted =
          T_world_prev_ * (constant_velocity_ ? velocity_ : Eigen::Isometry3d::Identity());
      const Eigen::Isometry3d guess = T_world_ref_.inverse() * predicted;
      bool ok = false;
      double share = 0;
      Eigen::Isometry3d T_ref_cur = guess;
      std::string status;
      if (gicp_) {
#ifdef RGBDFLOW_HAVE_PCL
        const auto& s = cur_.levels[0];
        const auto& t = ref_.levels[0];
        const auto r = mapping::pcl_register({&s.vertices, nullptr}, {&t.vertices, nullptr}, guess, pcl_);
        ok = r.valid;
        status = r.status;
        share = 1.0;
        if (ok) T_ref_cur = r.T_target_source;
        rel.inliers = r.source_points;
        rel.residual = std::sqrt(std::max(0.0, r.fitness));
#endif
      } else {
        const mapping::IcpResult r = mapping::align_projective(cur_, ref_, guess, opt_);
        ok = r.valid;
        status = r.status;
        share = r.inlier_share;
        if (ok) T_ref_cur = r.T_ref_cur;
        rel.inliers = r.inliers;
        rel.residual = r.rms_m;
      }
      Eigen::Isometry3d T_world_cur = T_world_ref_ * T_ref_cur;
      // Keep the chained pose on SO(3): Isometry3d::inverse() assumes it, so rounding
      // errors would otherwise compound frame after frame.
      T_world_cur.linear() = Eigen::Quaterniond(T_world_cur.linear()).normalized().toRotationMatrix();
      pose.T_world_camera = T_world_cur;
      pose.valid = ok;
      if (!ok) {
        pose.status = "frame " + std::to_string(h.seq) + ": " + status + " (pose predicted)";
        ctx.warn("icp: " + pose.status);
      }
      rel.ref_seq = prev_seq_;
      rel.T_ref_cur = T_world_prev_.inverse() * T_world_cur;
      rel.valid = ok;
      rel.status = ok ? "ok" : status;
      velocity_ = ok ? rel.T_ref_cur : Eigen::Isometry3d::Identity();
      T_world_prev_ = T_world_cur;
      const double angle = Eigen::AngleAxisd(T_ref_cur.linear()).angle();
      const bool new_kf = !keyframe_mode_ || !ok || T_ref_cur.translation().norm() > kf_translation_m_ ||
                          angle > kf_rotation_rad_ || share < kf_min_share_;
      if (new_kf) {
        std::swap(ref_, cur_);
        T_world_ref_ = T_world_cur;
      }
    }
    prev_seq_ = h.seq;
    ctx.emit(kPose, std::move(pose));
    ctx.emit(kRelative, std::move(rel));
  }

 private:
  mapping::IcpOptions opt_;
#ifdef RGBDFLOW_HAVE_PCL
  mapping::PclRegistrationOptions pcl_;
#endif
  bool gicp_ = false, keyframe_mode_ = true, anchor_gt_ = false, constant_velocity_ = true;
  double kf_translation_m_ = 0.1, kf_rotation_rad_ = 0.087, kf_min_share_ = 0.6;
  mapping::DepthPyramid ref_, cur_;  // swapped, never reallocated
  bool have_ref_ = false;
  Eigen::Isometry3d T_world_ref_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_prev_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();
  std::uint64_t prev_seq_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::IcpNode, "icp")
