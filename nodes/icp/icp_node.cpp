// icp: depth camera tracking (section 3.4.1 of the enhanced-mapping method) by
// mapping::DepthTracker (algo/depth_tracking): projective point-to-plane ICP or PCL GICP
// against the previous frame, a keyframe or a TSDF model ray-cast at the prediction
// (KinectFusion). Rejected alignments fall back, each use a counted warning, the totals
// at end of stream. Threading: stateful, one instance (TBB inside for the model).
//
//   icp: { type: icp, inputs: { frame: camera.frame }, params: { reference: model, anchor: ground_truth } }
#include "rgbdflow/depth_tracking/depth_tracker.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class IcpNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame (depth in metres)"};
  static constexpr Output<PoseStamped> kPose{"pose", "T_world_camera of the depth camera"};
  static constexpr Output<RelativePose> kRelative{"relative", "metric T_prev_cur, ICP information"};

  struct Options {
    enum class Anchor { kFirst, kGroundTruth };
    Anchor anchor = Anchor::kFirst;  ///< the first frame's pose: identity, or its ground truth
  };

  static void describe(NodeSpec& s) {
    using T = mapping::TrackerOptions;
    using I = mapping::IcpOptions;
    using G = mapping::PclRegistrationOptions;
    using mapping::TrackMethod, mapping::TrackReference;
    const auto ranged = [&s](auto member, const char* name, const char* doc, double lo, double hi,
                             const char* unit = "") { s.param(member, name, doc).range(lo, hi).unit(unit); };
    s.doc("Depth camera tracking: projective ICP or PCL GICP to a frame, keyframe or TSDF model.");
    s.input(kFrame).output(kPose).output(kRelative);
    s.param(&T::method, "method", mapping::track_method_names(), "alignment method");
    s.param(&T::reference, "reference", mapping::track_reference_names(),
            "align to the previous frame, a sliding keyframe or the fused TSDF model (frame-to-model)");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const auto o = c.params.bind<T>();
#ifndef RGBDFLOW_HAVE_PCL
      if (o.method == TrackMethod::kGicp) e.error("method", "'gicp' needs PCL, which this build has not");
#endif
      if (o.method == TrackMethod::kGicp && o.reference == TrackReference::kModel)
        e.error("method", "'gicp' works with reference frame or keyframe, not model");
    });
    s.param(&Options::anchor, "anchor",
            {{"first", Options::Anchor::kFirst}, {"ground_truth", Options::Anchor::kGroundTruth}},
            "world frame: the first frame, or the first frame's ground truth");
    ranged(&I::levels, "levels", "pyramid levels", 1, 6);
    s.param(&I::iterations, "iterations", "Gauss-Newton iterations per level, finest first");
    ranged(&I::finest_stride, "finest_stride", "source pixel stride at full resolution", 1, 8);
    ranged(&I::min_depth_m, "min_depth_m", "closer depth is ignored", 0, 100, "m");
    ranged(&I::max_depth_m, "max_depth_m", "farther depth is ignored", 0.1, 100, "m");
    ranged(&I::max_distance_m, "max_distance_m", "association gate (x2 per coarser level)", 1e-4, 10, "m");
    ranged(&I::min_normal_cos, "min_normal_cos", "minimum cosine between associated normals", -1, 1);
    s.param(&I::kernel, "kernel", mapping::robust_kernel_names(), "robust kernel");
    ranged(&I::kernel_m, "kernel_m", "Huber delta / Tukey c", 1e-5, 1, "m");
    s.param(&I::noise_weighting, "noise_weighting", "residuals over the depth noise (sigma ~ z^2)");
    ranged(&I::min_condition, "min_condition", "smallest / largest normal-equation eigenvalue", 0, 1);
    s.param(&T::constant_velocity, "constant_velocity", "predict the motion with the last one");
    s.param(&T::fallback_to_frame, "fallback_to_frame", "rejected model / keyframe: try frame-to-frame");
    ranged(&T::min_inlier_share, "min_inlier_share", "fewer associations: rejected", 0, 1);
    ranged(&T::max_rms_m, "max_rms_m", "larger RMS residual: rejected", 1e-5, 10, "m");
    ranged(&T::max_correction_m, "max_correction_m", "farther from the prediction: rejected", 1e-4, 100, "m");
    ranged(&T::max_correction_deg, "max_correction_deg", "turned farther: rejected", 0.01, 180, "deg");
    ranged(&T::model_voxel_m, "model_voxel_m", "TSDF voxel of the model", 1e-3, 1, "m");
    ranged(&T::model_truncation_m, "model_truncation_m", "TSDF truncation of the model", 1e-3, 10, "m");
    ranged(&T::model_depth_max_m, "model_depth_max_m", "depth fused and ray-cast up to", 0.1, 100, "m");
    ranged(&T::model_max_weight, "model_max_weight", "running-average weight cap of the model", 1, 1e6);
    ranged(&T::model_level, "model_level", "pyramid level the model is ray-cast at (< levels)", 0, 5);
    ranged(&T::model_min_coverage, "model_min_coverage", "ray-cast hits / valid pixels: fall back below", 0,
           1);
    ranged(&T::keyframe_translation_m, "keyframe_translation_m", "new keyframe beyond this", 0, 100, "m");
    ranged(&T::keyframe_rotation_deg, "keyframe_rotation_deg", "new keyframe beyond this", 0, 180, "deg");
    ranged(&T::keyframe_min_inlier_share, "keyframe_min_inlier_share", "new keyframe below this", 0, 1);
    ranged(&G::voxel_m, "gicp_voxel_m", "GICP voxel downsampling", 0.001, 1, "m");
    ranged(&G::max_correspondence_m, "gicp_max_correspondence_m", "GICP correspondence gate", 0.001, 10, "m");
    ranged(&G::max_iterations, "gicp_iterations", "GICP iterations", 1, 1000);
    s.param(&G::fast_search, "gicp_fast_search", "own kd-tree, not FLANN (Debian's: OpenMP per query)");
  }

  explicit IcpNode(const NodeConfig& c) : o_(c.params.bind<Options>()), tracker_(tracker_options(c.params)) {}

  void process(Context& ctx) override {
    const auto f = ctx.get(kFrame);
    const std::uint64_t seq = ctx.header_of(kFrame).seq;
    const bool first = tracker_.first(), anchor_gt = o_.anchor == Options::Anchor::kGroundTruth;
    if (first && anchor_gt && !f->T_world_camera_gt)
      ctx.warn("icp: anchor ground_truth but the first frame has none");
    const Eigen::Isometry3d T_world_first =
        anchor_gt && f->T_world_camera_gt ? *f->T_world_camera_gt : Eigen::Isometry3d::Identity();
    const mapping::TrackResult r = tracker_.track(f->depth, f->depth_camera, T_world_first);
    PoseStamped pose{r.T_world_camera, f->stamp_s, r.valid, {}};
    if (!first && r.status != "ok")
      ctx.warn("icp: " + (pose.status = "frame " + std::to_string(seq) + ": " + r.status));
    ctx.emit(kPose, std::move(pose));
    ctx.emit(kRelative, mapping::relative_pose(r, first ? seq : prev_seq_, seq, key_seq_));  // + information
    prev_seq_ = seq;
    if (r.new_keyframe) key_seq_ = seq;
  }

  void flush(Context& ctx) override {
    if (tracker_.counts().fallbacks() > 0) ctx.warn("icp: " + tracker_.summary());
  }

 private:
  static mapping::TrackerOptions tracker_options(const Params& p) {
    auto o = p.bind<mapping::TrackerOptions>();
    o.icp = p.bind<mapping::IcpOptions>();
    o.gicp = p.bind<mapping::PclRegistrationOptions>();
    return o;
  }

  Options o_;
  mapping::DepthTracker tracker_;
  std::uint64_t prev_seq_ = 0, key_seq_ = RelativePose::kSameAsRef;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::IcpNode, "icp")
