// Plane odometry on plain types with exact truth: the planes of a fixed world seen from
// a camera on a known path. PlaneOdometry's policy (reference frames, constant-velocity
// prediction of skipped frames, re-initialisation) and PlanePointOdometry on the Planes
// type (plane filter, gated frames, the reference frame's seq).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rgbdflow/planes/plane_odometry.hpp"

namespace rp = rgbdflow::planes;

namespace {

struct WorldPlane {
  Eigen::Vector3d n;
  double d;
  Eigen::Vector3d c;  ///< a point on it
};

// Floor, two walls and a slanted panel of a 4 x 4 m room.
std::vector<WorldPlane> world() {
  std::vector<WorldPlane> w = {{Eigen::Vector3d(0, 0, 1), 0, Eigen::Vector3d(1, 1, 0)},
                               {Eigen::Vector3d(-1, 0, 0), 4, Eigen::Vector3d(4, 1, 1)},
                               {Eigen::Vector3d(0, -1, 0), 4, Eigen::Vector3d(1, 4, 1)},
                               {Eigen::Vector3d(-1, -1, 0.5).normalized(), 0, Eigen::Vector3d(3, 3, 1)}};
  w[3].d = -w[3].n.dot(w[3].c);
  return w;
}

// Camera k = camera 0 moved k times by the same body-frame step (3 cm forward, 0.5 cm
// sideways, 0.5 deg about the vertical): a constant velocity.
Eigen::Isometry3d T_world_camera(int k) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.5, 0.5, 1.2);
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  step.translation() = Eigen::Vector3d(0.03, 0.005, 0);
  for (int i = 0; i < k; ++i) T = T * step;
  return T;
}

// The world planes in camera k: n_c = R^T n_w, d_c = d_w + n_w . t.
std::vector<rp::PlaneObservation> observe(int k) {
  const Eigen::Isometry3d T = T_world_camera(k);
  std::vector<rp::PlaneObservation> out;
  for (const auto& p : world()) {
    rp::PlaneObservation o;
    o.normal = T.linear().transpose() * p.n;
    o.d = p.d + p.n.dot(T.translation());
    o.centroid = T.inverse() * p.c;
    out.push_back(o);
  }
  return out;
}

rgbdflow::Planes planes_type(int k, std::int64_t inliers = 5000) {
  rgbdflow::Planes out;
  const auto obs = observe(k);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    rgbdflow::Plane p;
    p.normal = obs[i].normal;
    p.d = obs[i].d;
    p.centroid = obs[i].centroid;
    p.label = static_cast<int>(i + 1);
    p.inliers = inliers;
    p.area_m2 = 1.0;
    p.rms_m = 0.002;
    out.planes.push_back(p);
  }
  out.stamp_s = k / 30.0;
  out.index = static_cast<std::uint64_t>(k);
  return out;
}

double error(const Eigen::Isometry3d& est, int k) {
  const Eigen::Isometry3d gt = T_world_camera(0).inverse() * T_world_camera(k);
  return (gt.matrix() - est.matrix()).norm();
}

}  // namespace

TEST(PlaneOdometry, TracksExactPlanesAndReplacesTheReferenceEveryKeyframe) {
  rp::OdometryOptions policy;
  policy.keyframe_every = 3;
  rp::PlaneOdometry odo({}, policy);
  for (int k = 0; k < 10; ++k) {
    const rp::PlaneOdometry::Step st = odo.track(observe(k));
    ASSERT_TRUE(st.valid) << k << ": " << st.status;
    EXPECT_LT(error(st.T_world_camera, k), 1e-9) << k;
    EXPECT_EQ(odo.reference_changed(), k % 3 == 0) << k;
    if (k > 0) {
      EXPECT_EQ(st.motion.matches.size(), 4u);
    }
  }
}

TEST(PlaneOdometry, SkippedFramesArePredictedAtConstantVelocity) {
  rp::PlaneOdometry odo({}, {});
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(odo.track(observe(k)).valid);
  const rp::PlaneOdometry::Step skipped = odo.track(observe(3), true);
  EXPECT_FALSE(skipped.valid);
  EXPECT_EQ(skipped.status, "skipped");
  // The path is a constant screw motion, so the prediction is exact.
  EXPECT_LT(error(skipped.T_world_camera, 3), 1e-9);
  EXPECT_FALSE(odo.reference_changed());
  const rp::PlaneOdometry::Step next = odo.track(observe(4));
  ASSERT_TRUE(next.valid) << next.status;
  EXPECT_LT(error(next.T_world_camera, 4), 1e-9);
}

TEST(PlaneOdometry, ReinitialisesAfterMaxLostRejectedFrames) {
  rp::OdometryOptions policy;
  policy.max_lost = 2;
  rp::PlaneOdometry odo({}, policy);
  ASSERT_TRUE(odo.track(observe(0)).valid);
  ASSERT_TRUE(odo.track(observe(1)).valid);
  const std::vector<rp::PlaneObservation> none;
  const rp::PlaneOdometry::Step lost1 = odo.track(none);
  EXPECT_FALSE(lost1.valid);
  EXPECT_EQ(lost1.status.find("re-initialised"), std::string::npos);
  const rp::PlaneOdometry::Step lost2 = odo.track(none);
  EXPECT_FALSE(lost2.valid);
  EXPECT_NE(lost2.status.find("re-initialised"), std::string::npos) << lost2.status;
  EXPECT_TRUE(odo.reference_changed());
  EXPECT_LT(error(lost2.T_world_camera, 3), 1e-9);  // predicted at constant velocity
}

TEST(PlanePointOdometry, EmitsPosesAndRelativePosesAgainstTheReferenceSeq) {
  rp::OdometryOptions policy;
  policy.keyframe_every = 2;
  rp::PlanePointOdometry odo({}, policy, {});
  const std::uint64_t ref[] = {0, 0, 0, 2, 2, 4};
  for (int k = 0; k < 6; ++k) {
    const rp::OdometryStep st = odo.track(planes_type(k), nullptr, nullptr, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(st.pose.valid) << k << ": " << st.pose.status;
    EXPECT_EQ(st.pose.stamp_s, k / 30.0);
    EXPECT_LT(error(st.pose.T_world_camera, k), 1e-9) << k;
    EXPECT_EQ(st.relative.cur_seq, static_cast<std::uint64_t>(k));
    EXPECT_EQ(st.relative.ref_seq, ref[k]) << k;
    EXPECT_TRUE(st.relative.valid);
    if (k > 0) {
      EXPECT_EQ(st.relative.inliers, 4) << k;
    }
  }
}

TEST(PlanePointOdometry, GatedFramesAreOnlyPredicted) {
  rp::PlanePointOdometry odo;
  ASSERT_TRUE(odo.track(planes_type(0), nullptr, nullptr, 0).pose.valid);
  rgbdflow::Quality q;
  q.gated = true;
  q.status = "sharpness 0.1 < 0.3";
  const rp::OdometryStep st = odo.track(planes_type(1), &q, nullptr, 1);
  EXPECT_FALSE(st.pose.valid);
  EXPECT_FALSE(st.relative.valid);
  EXPECT_EQ(st.pose.status, "gated: sharpness 0.1 < 0.3");
  EXPECT_EQ(st.relative.status, st.pose.status);
  EXPECT_EQ(st.relative.ref_seq, 0u);
  q.gated = false;
  const rp::OdometryStep next = odo.track(planes_type(2), &q, nullptr, 2);
  ASSERT_TRUE(next.pose.valid) << next.pose.status;
  EXPECT_EQ(next.relative.ref_seq, 0u);
}

TEST(PlanePointOdometry, PlanesWithFewerInliersAreNotTracked) {
  rp::PointSupportOptions points;
  points.min_plane_inliers = 6000;
  rp::PlanePointOdometry odo({}, {}, points);
  ASSERT_TRUE(odo.track(planes_type(0, 8000), nullptr, nullptr, 0).pose.valid);
  const rp::OdometryStep small = odo.track(planes_type(1, 5000), nullptr, nullptr, 1);
  EXPECT_FALSE(small.pose.valid);
  EXPECT_NE(small.pose.status.find("fewer than 3"), std::string::npos) << small.pose.status;
  EXPECT_EQ(small.relative.inliers, 0);
  EXPECT_TRUE(odo.track(planes_type(2, 8000), nullptr, nullptr, 2).pose.valid);
}
