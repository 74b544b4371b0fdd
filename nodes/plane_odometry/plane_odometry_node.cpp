// plane_odometry: camera motion from planes matched between the current frame and the
// reference (last key) frame. Rotation from the matched normals (weighted Kabsch /
// SVD), translation from the plane constraints at the plane centroids of at least
// three planes with independent normals. With fewer (only 1-2 planes, or parallel
// ones) and a `features` input: SIFT keypoints lying on the planes are lifted to 3-D
// (ray / plane intersection, checked against the label image and the depth) and
// matched to the reference frame's; two non-parallel normals give the rotation and two
// translation axes, the points the third axis (1-point RANSAC); fewer give everything
// from the points (3-point RANSAC + Umeyama). The pose is rejected when a residual
// exceeds its threshold (then the constant-velocity prediction is emitted, marked
// invalid, and the reference frame is kept).
//
// Inputs:  planes    Planes        planes of each frame (planes node)
//          quality   Quality       optional: gated frames are not tracked (pose invalid)
//          features  Features      optional: SIFT keypoints of the same frame (sift node; its
//                                  `frame` gives T_color_depth and the depth check)
// Outputs: pose      PoseStamped   T_world_camera (world = the first frame's camera)
//          relative  RelativePose  T_ref_cur against the reference frame, residual,
//                                  inliers = plane matches + point inliers (point fallback)
// Params:  match_angle_deg            double 8     match: normal angle after the prior [deg]
//          match_offset_m             double 0.08  match: plane offset after the prior [m]
//          min_conditioning           double 0.15  smallest singular value of the normals / sqrt(n)
//          max_rotation_residual_deg  double 1.5   reject above [deg]
//          max_translation_residual_m double 0.02  reject above [m]
//          min_inliers                int    0     ignore smaller planes [px]
//          constant_velocity          bool   true  prior for matching
//          prior_weight               double 0.01  normals span 2-D only: unobserved translation from the
//                                                  constant-velocity prior (0: reject)
//          max_lost                   int    3     re-initialise after n rejected frames
//          keyframe_every             int    5     reference replaced after n tracked frames (or < 4 matches)
//          point_inlier_m             double 0.015 point fallback: RANSAC inlier distance [m]
//          min_point_inliers          int    8     point fallback: fewer inliers reject the frame
//          match_ratio                double 0.8   keypoint matching: Lowe ratio (mutual check on)
// Threading: stateful (reference frame), one instance; < 0.1 ms per frame on planes alone,
// ~2-5 ms with keypoints (brute-force matching of the lifted keypoints).
//
//   odom:
//     type: plane_odometry
//     inputs: { planes: planes.planes, quality: score.quality, features: sift.features }
//
// Implements n_ref = R n_cur, d_ref = d_cur - n_ref . t (plane transformation) with
// R = argmax sum w n_ref . R n_cur and, at the centroids c, n_ref . (R c_cur + t) + d_ref = 0,
// w = flatness; point fallback p_ref = R p_cur + t (Umeyama).
#include "plane_odometry/algo/plane_points.hpp"
#include "planes/algo/plane_fit.hpp"
#include "planes/algo/plane_motion.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class PlaneOdometryNode : public Node {
 public:
  static constexpr Input<Planes> kPlanes{"planes", "planes of the frame"};
  static constexpr Input<Quality> kQuality{"quality", "frame quality; gated frames are skipped", true};
  static constexpr Input<Features> kFeatures{"features", "keypoints of the frame (fallback on points)", true};
  static constexpr Output<PoseStamped> kPose{"pose", "T_world_camera (invalid when rejected or skipped)"};
  static constexpr Output<RelativePose> kRelative{"relative", "motion against the reference frame"};

  static void describe(NodeSpec& s) {
    s.doc(
        "Camera motion from matched planes (rotation from normals, translation from three planes), "
        "SIFT points on the planes when fewer planes exist.");
    s.input(kPlanes).input(kQuality).input(kFeatures).output(kPose).output(kRelative);
    s.param("match_angle_deg", 8.0, "match: normal angle after the prior").range(0, 90).unit("deg");
    s.param("match_offset_m", 0.08, "match: plane offset after the prior").min(0).unit("m");
    s.param("min_conditioning", 0.15, "smallest singular value of the matched normals / sqrt(n)").range(0, 1);
    s.param("max_rotation_residual_deg", 1.5, "reject above this normal misalignment").min(0).unit("deg");
    s.param("max_translation_residual_m", 0.02, "reject above this plane-offset residual").min(0).unit("m");
    s.param("min_inliers", 0, "ignore planes with fewer pixels").min(0).unit("px");
    s.param("constant_velocity", true, "use the previous motion as the matching prior");
    s.param("prior_weight", 0.01,
            "normals spanning only 2-D: unobserved translation from the constant-velocity prior "
            "with this weight; 0: reject such frames")
        .min(0);
    s.param("max_lost", 3, "re-initialise on the current frame after this many rejected frames").min(1);
    s.param("keyframe_every", 5, "replace the reference after this many tracked frames (1: frame to frame)")
        .min(1);
    s.param("point_inlier_m", 0.015, "point fallback: RANSAC inlier distance").min(0).unit("m");
    s.param("min_point_inliers", 8, "point fallback: fewer inliers reject the frame").min(3);
    s.param("match_ratio", 0.8, "keypoint matching: Lowe ratio (mutual check on)").range(0.1, 1);
  }

  explicit PlaneOdometryNode(const NodeConfig& c)
      : odo_(options(c.params), c.params.get<bool>("constant_velocity"), c.params.get<int>("keyframe_every"),
             c.params.get<int>("max_lost")),
        min_inliers_(c.params.get<std::int64_t>("min_inliers")) {
    match_.algorithm = colour::MatchAlgorithm::kBruteForce;  // a few hundred lifted keypoints
    match_.ratio = c.params.get<double>("match_ratio");
  }

  void process(Context& ctx) override {
    const auto pl = ctx.get(kPlanes);
    const auto q = ctx.get(kQuality);
    std::vector<planes::PlaneObservation> obs;
    for (const auto& p : pl->planes)
      if (p.inliers >= min_inliers_)
        obs.push_back({p.normal, p.d, p.centroid, planes::flatness(p.area_m2, p.rms_m)});
    const bool skip = q && q->gated;
    planes::LiftedFeatures lifted;
    std::vector<planes::PointMatch> points;
    if (const auto f = ctx.get(kFeatures); f && !skip) {
      std::vector<planes::PlaneGeometry> geo;
      for (const auto& p : pl->planes) geo.push_back({p.normal, p.d, p.label});
      const PinholeCamera& cc = f->camera;
      const PinholeCamera& dc = pl->camera;
      lifted = planes::lift_features(f->keypoints, f->descriptors, {cc.fx, cc.fy, cc.cx, cc.cy},
                                     f->frame ? f->frame->T_color_depth : Eigen::Isometry3d::Identity(), geo,
                                     pl->labels, {dc.fx, dc.fy, dc.cx, dc.cy},
                                     f->frame ? f->frame->depth : cv::Mat());
      points = planes::match_lifted(ref_points_, lifted, match_);
    }
    const planes::PlaneOdometry::Step st = odo_.track(obs, skip, points.empty() ? nullptr : &points);
    if (odo_.reference_changed() && !skip) ref_points_ = std::move(lifted);
    PoseStamped pose{st.T_world_camera, pl->stamp_s, st.valid, skip ? "gated: " + q->status : st.status};
    RelativePose rel;
    rel.T_ref_cur = st.motion.T_ref_cur;
    rel.cur_seq = ctx.header().seq;
    rel.ref_seq = ref_seq_;
    if (odo_.reference_changed() && !skip) ref_seq_ = ctx.header().seq;  // also on re-initialisation
    rel.valid = st.valid;
    rel.status = pose.status;
    rel.inliers = static_cast<int>(st.motion.matches.size()) + st.motion.point_inliers;
    rel.residual = st.motion.translation_residual_m;
    ctx.emit(kPose, std::move(pose));
    ctx.emit(kRelative, std::move(rel));
  }

 private:
  static planes::MotionOptions options(const Params& p) {
    planes::MotionOptions o;
    o.match_angle_deg = p.get<double>("match_angle_deg");
    o.match_offset_m = p.get<double>("match_offset_m");
    o.min_conditioning = p.get<double>("min_conditioning");
    o.max_rotation_residual_deg = p.get<double>("max_rotation_residual_deg");
    o.max_translation_residual_m = p.get<double>("max_translation_residual_m");
    o.prior_weight = p.get<double>("prior_weight");
    o.point_inlier_m = p.get<double>("point_inlier_m");
    o.min_point_inliers = p.get<int>("min_point_inliers");
    return o;
  }
  planes::PlaneOdometry odo_;
  colour::MatchOptions match_;
  planes::LiftedFeatures ref_points_;  ///< keypoints of the reference frame on its planes
  std::int64_t min_inliers_ = 0;
  std::uint64_t ref_seq_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlaneOdometryNode, "plane_odometry")
