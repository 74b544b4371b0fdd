// Plane odometry of a stream of frames with keypoint support (see plane_odometry.hpp).
#include "rgbdflow/planes/plane_odometry.hpp"

#include <utility>
#include <vector>

#include "rgbdflow/planes/plane_fit.hpp"

namespace rgbdflow::planes {

PlanePointOdometry::PlanePointOdometry(const MotionOptions& motion, const OdometryOptions& policy,
                                       const PointSupportOptions& points)
    : odo_(motion, policy), o_(points) {
  match_.algorithm = colour::MatchAlgorithm::kBruteForce;  // a few hundred lifted keypoints
  match_.ratio = o_.match_ratio;
}

OdometryStep PlanePointOdometry::track(const Planes& planes, const Quality* quality, const Features* features,
                                       std::uint64_t seq) {
  std::vector<PlaneObservation> obs;
  for (const auto& p : planes.planes)
    if (p.inliers >= o_.min_plane_inliers)
      obs.push_back({p.normal, p.d, p.centroid, flatness(p.area_m2, p.rms_m)});
  const bool skip = quality && quality->gated;
  LiftedFeatures lifted;
  std::vector<PointMatch> points;
  if (features && !skip) {
    std::vector<PlaneGeometry> geo;
    for (const auto& p : planes.planes) geo.push_back({p.normal, p.d, p.label});
    const RgbdFrame* frame = features->frame.get();
    lifted = lift_features(features->keypoints, features->descriptors, features->camera,
                           frame ? frame->T_color_depth : Eigen::Isometry3d::Identity(), geo, planes.labels,
                           planes.camera, frame ? frame->depth : cv::Mat(), o_.lift);
    points = match_lifted(ref_points_, lifted, match_);
  }
  const PlaneOdometry::Step st = odo_.track(obs, skip, points.empty() ? nullptr : &points);
  const bool new_reference = odo_.reference_changed() && !skip;  // also on re-initialisation
  if (new_reference) ref_points_ = std::move(lifted);

  OdometryStep out;
  out.pose = {st.T_world_camera, planes.stamp_s, st.valid, skip ? "gated: " + quality->status : st.status};
  RelativePose& rel = out.relative;
  rel.T_ref_cur = st.motion.T_ref_cur;
  rel.cur_seq = seq;
  rel.ref_seq = ref_seq_;
  rel.valid = st.valid;
  rel.status = out.pose.status;
  rel.inliers = static_cast<int>(st.motion.matches.size()) + st.motion.point_inliers;
  rel.residual = st.motion.translation_residual_m;
  if (new_reference) ref_seq_ = seq;
  return out;
}

}  // namespace rgbdflow::planes
