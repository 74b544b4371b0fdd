// plane_odometry: camera motion from planes matched against the reference frame (rotation
// from the normals by weighted Kabsch, translation from the plane constraints at the
// centroids), with SIFT keypoints lifted onto the planes for the axes 1-2 planes leave
// open (rgbdflow_planes, plane_motion.hpp and plane_odometry.hpp). A rejected or gated
// frame gets the constant-velocity prediction, marked invalid.
// Threading: stateful (reference frame), one instance.
//   odom: { type: plane_odometry, inputs: { planes: planes.planes, quality: score.quality, features:
//   sift.features } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_odometry.hpp"

namespace rgbdflow {

class PlaneOdometryNode : public Node {
 public:
  static constexpr Input<Planes> kPlanes{"planes", "planes of the frame"};
  static constexpr Input<Quality> kQuality{"quality", "frame quality; gated frames are skipped", true};
  static constexpr Input<Features> kFeatures{"features", "keypoints of the frame (fallback on points)", true};
  static constexpr Output<PoseStamped> kPose{"pose", "T_world_camera (invalid when rejected or skipped)"};
  static constexpr Output<RelativePose> kRelative{"relative", "motion against the reference frame"};

  static void describe(NodeSpec& s) {
    using M = planes::MotionOptions;
    using P = planes::OdometryOptions;
    using S = planes::PointSupportOptions;
    s.doc(
        "Camera motion from matched planes (rotation from normals, translation from three planes), "
        "SIFT points on the planes when fewer planes exist.");
    s.input(kPlanes).input(kQuality).input(kFeatures).output(kPose).output(kRelative);
    s.param(&M::match_angle_deg, "match_angle_deg", "match: normal angle after the prior")
        .range(0, 90)
        .unit("deg");
    s.param(&M::match_offset_m, "match_offset_m", "match: plane offset after the prior").min(0).unit("m");
    s.param(&M::min_conditioning, "min_conditioning",
            "smallest singular value of the matched normals / sqrt(n)")
        .range(0, 1);
    s.param(&M::max_rotation_residual_deg, "max_rotation_residual_deg",
            "reject above this normal misalignment")
        .min(0)
        .unit("deg");
    s.param(&M::max_translation_residual_m, "max_translation_residual_m",
            "reject above this plane-offset residual")
        .min(0)
        .unit("m");
    s.param(&S::min_plane_inliers, "min_inliers", "ignore planes with fewer pixels").min(0).unit("px");
    s.param(&P::constant_velocity, "constant_velocity", "use the previous motion as the matching prior");
    s.param(&M::prior_weight, "prior_weight",
            "normals spanning only 2-D: unobserved translation from the constant-velocity prior "
            "with this weight; 0: reject such frames")
        .min(0);
    s.param(&P::max_lost, "max_lost", "re-initialise on the current frame after this many rejected frames")
        .min(1);
    s.param(&P::keyframe_every, "keyframe_every",
            "replace the reference after this many tracked frames (1: frame to frame)")
        .min(1);
    s.param(&M::point_inlier_m, "point_inlier_m", "point fallback: RANSAC inlier distance").min(0).unit("m");
    s.param(&M::min_point_inliers, "min_point_inliers", "point fallback: fewer inliers reject the frame")
        .min(3);
    s.param(&S::match_ratio, "match_ratio", "keypoint matching: Lowe ratio (mutual check on)").range(0.1, 1);
  }

  explicit PlaneOdometryNode(const NodeConfig& c)
      : odo_(c.params.bind<planes::MotionOptions>(), c.params.bind<planes::OdometryOptions>(),
             c.params.bind<planes::PointSupportOptions>()) {}

  void process(Context& ctx) override {
    const auto q = ctx.get(kQuality);
    const auto f = ctx.get(kFeatures);
    planes::OdometryStep st = odo_.track(*ctx.get(kPlanes), q.get(), f.get(), ctx.header().seq);
    ctx.emit(kPose, std::move(st.pose));
    ctx.emit(kRelative, std::move(st.relative));
  }

 private:
  planes::PlanePointOdometry odo_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlaneOdometryNode, "plane_odometry")
