// Depth tracking against frame, keyframe and ray-cast TSDF model on rendered depth with
// a known trajectory; the TSDF ray-cast itself; counted fallbacks.
#include "rgbdflow/depth_tracking/depth_tracker.hpp"

#include <cstdio>
#include <cstdlib>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "box_scene.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow::mapping {
namespace {

double rot_err_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

// A smooth path through the box room: 1.2 cm and ~0.4 deg per frame.
Eigen::Isometry3d path(int i) {
  const double s = i;
  return test::pose(0.004 * s, 0.006 * std::sin(0.1 * s), 0.002 * s, 0.012 * s, -0.003 * s, -0.5 + 0.004 * s);
}

TEST(TsdfRaycast, MatchesTheFusedDepth) {
  const test::BoxScene scene;
  const auto k = test::vga();
  vdb::TsdfOptions o;
  o.voxel_m = 0.01;
  o.truncation_m = 0.04;
  o.depth_max_m = 4.0;
  o.color = false;
  vdb::TsdfVolume volume(o);
  const Eigen::Isometry3d T = test::pose(0.05, -0.1, 0.02, 0.1, 0, 0);
  const cv::Mat depth = test::render_depth(scene, T, k, 0.0, 1, 4.0);
  vdb::DepthObservation obs;
  obs.depth = depth;
  obs.depth_camera = k;
  obs.T_world_camera = T;
  ASSERT_TRUE(volume.integrate(obs).integrated);
  const vdb::RaycastResult r = volume.raycast(T, obs.depth_camera);
  ASSERT_EQ(r.depth.type(), CV_32FC1);
  ASSERT_EQ(r.normals.type(), CV_32FC3);
  int valid = 0, close = 0, facing = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const float d = depth.at<float>(v, u);
      if (!(d > 0.2f)) continue;
      ++valid;
      const float z = r.depth.at<float>(v, u);
      if (!(z > 0)) continue;
      if (std::abs(z - d) < 0.003f) ++close;
      const cv::Vec3f n = r.normals.at<cv::Vec3f>(v, u);
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      if (Eigen::Vector3d(n[0], n[1], n[2]).dot(ray) < 0) ++facing;
    }
  ASSERT_GT(valid, 100000);
  EXPECT_GT(static_cast<double>(r.hit_pixels) / valid, 0.85);  // edges and grazing views miss
  EXPECT_GT(static_cast<double>(close) / static_cast<double>(r.hit_pixels), 0.95);  // within 3 mm
  EXPECT_EQ(facing, r.hit_pixels);
  // No surface where nothing was fused: looking the other way.
  const vdb::RaycastResult back = volume.raycast(T * test::pose(0, M_PI, 0, 0, 0, 0), obs.depth_camera);
  EXPECT_EQ(back.hit_pixels, 0);
}

TEST(TsdfRaycast, HalfResolutionMatchesTheFusedDepth) {
  // The tracker casts at the pyramid level it aligns to: a 320x240 camera of the same
  // view (pixel centres at integers) sees the surface the full-resolution depth fused.
  const test::BoxScene scene;
  const auto k = test::vga();
  vdb::TsdfOptions o;
  o.color = false;
  o.weight_falloff = false;
  vdb::TsdfVolume volume(o);
  const Eigen::Isometry3d T = test::pose(0.05, -0.1, 0.02, 0.1, 0, 0);
  vdb::DepthObservation obs;
  obs.depth = test::render_depth(scene, T, k, 0.0, 1, 4.0);
  obs.depth_camera = k;
  obs.T_world_camera = T;
  ASSERT_TRUE(volume.integrate(obs).integrated);
  const PinholeCamera half{k.width / 2, k.height / 2,           k.fx / 2,
                           k.fy / 2,    (k.cx + 0.5) / 2 - 0.5, (k.cy + 0.5) / 2 - 0.5};
  const cv::Mat truth = test::render_depth(scene, T, half, 0.0, 1, 4.0);
  for (const auto normals : {vdb::RaycastNormals::kCellGradient, vdb::RaycastNormals::kCentralDifference}) {
    vdb::RaycastOptions ro;
    ro.normals = normals;
    ro.start_hint = truth;  // the tracker's hint: the frame's own depth at that level
    ro.hint_margin_m = 0.18;
    ro.hinted_only = true;
    const vdb::RaycastResult r = volume.raycast(T, half, ro);
    int valid = 0, close = 0;
    double sum = 0;
    for (int v = 0; v < half.height; ++v)
      for (int u = 0; u < half.width; ++u) {
        const float d = truth.at<float>(v, u), z = r.depth.at<float>(v, u);
        if (!(d > 0.2f)) continue;
        ++valid;
        if (!(z > 0)) continue;
        if (std::abs(z - d) < 0.005f) ++close;
        sum += z - d;
      }
    ASSERT_GT(valid, 25000);
    EXPECT_GT(static_cast<double>(r.hit_pixels) / valid, 0.85);
    // Within 5 mm: between the full-resolution pixels the fused surface steps by the
    // per-pixel depth change of oblique planes (voxels take their nearest pixel's depth).
    EXPECT_GT(static_cast<double>(close) / static_cast<double>(r.hit_pixels), 0.9);
    EXPECT_LT(std::abs(sum / static_cast<double>(r.hit_pixels)), 5e-4);  // no bias [m]
  }
}

class TrackerReference : public ::testing::TestWithParam<TrackReference> {};

TEST_P(TrackerReference, FollowsAKnownPath) {
  const test::BoxScene scene;
  const auto k = test::vga();
  TrackerOptions o;
  o.reference = GetParam();
  DepthTracker tracker(o);
  Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
  const int n = 30;
  for (int i = 0; i < n; ++i) {
    const double noise = std::getenv("TRACKER_NOISE") ? std::atof(std::getenv("TRACKER_NOISE")) : 0.001;
    const cv::Mat d = test::render_depth(scene, path(i), k, noise, 10 + static_cast<unsigned>(i), 4.0);
    const TrackResult r = tracker.track(d, k, path(0));
    ASSERT_TRUE(r.valid) << "frame " << i << ": " << r.status;
    EXPECT_EQ(r.status, i == 0 ? "first frame" : "ok") << "frame " << i;
    last = r.T_world_camera;
    if (std::getenv("TRACKER_DEBUG"))
      std::printf("%d %s raycast %.0f fuse %.0f ms err %.2f mm rms %.2f share %.3f\n", i,
                  track_source_name(r.source), r.raycast_ms, r.fuse_ms,
                  (r.T_world_camera.translation() - path(i).translation()).norm() * 1e3, r.icp.rms_m * 1e3,
                  r.icp.inlier_share);
  }
  // Frame-to-frame accumulates the noise of every pair; keyframe and model do not.
  const double tol_m = GetParam() == TrackReference::kFrame ? 0.012 : 0.005;
  EXPECT_LT((last.translation() - path(n - 1).translation()).norm(), tol_m);
  EXPECT_LT(rot_err_deg(last, path(n - 1)), 0.3);
  const TrackerCounts& c = tracker.counts();
  EXPECT_EQ(c.frames, n);
  EXPECT_EQ(c.fallback_frame + c.fallback_velocity, 0);
  EXPECT_EQ(c.model + c.keyframe + c.frame, n - 1);
  EXPECT_EQ(tracker.model() != nullptr, GetParam() == TrackReference::kModel);
}

INSTANTIATE_TEST_SUITE_P(References, TrackerReference,
                         ::testing::Values(TrackReference::kFrame, TrackReference::kKeyframe,
                                           TrackReference::kModel));

TEST(Tracker, ModelFallbacksAreCountedAndRecover) {
  const test::BoxScene scene;
  const auto k = test::vga();
  TrackerOptions o;
  o.reference = TrackReference::kModel;
  DepthTracker tracker(o);
  for (int i = 0; i < 20; ++i) {
    cv::Mat d = test::render_depth(scene, path(i), k, 0.001, 10 + static_cast<unsigned>(i), 4.0);
    if (i == 10) d.setTo(0);  // a dropped depth frame
    const TrackResult r = tracker.track(d, k, path(0));
    if (i == 10) {
      EXPECT_FALSE(r.valid);
      EXPECT_EQ(r.source, TrackSource::kFallbackVelocity);
      EXPECT_NE(r.status.find("constant velocity"), std::string::npos) << r.status;
      EXPECT_FALSE(r.fused);
      // The prediction continues the motion.
      EXPECT_LT((r.T_world_camera.translation() - path(i).translation()).norm(), 0.005);
    } else if (i > 0) {
      EXPECT_TRUE(r.valid) << "frame " << i << ": " << r.status;
      EXPECT_EQ(r.source, TrackSource::kModel) << "frame " << i << ": " << r.status;
    }
    if (i == 19) {
      EXPECT_LT((r.T_world_camera.translation() - path(i).translation()).norm(), 0.005);
    }
  }
  const TrackerCounts& c = tracker.counts();
  EXPECT_EQ(c.fallback_velocity, 1);
  EXPECT_EQ(c.model, 18);
  EXPECT_GE(c.model_low_coverage, 1);  // the empty frame: no valid pixel to cover
  EXPECT_NE(c.summary().find("fallback constant velocity 1"), std::string::npos) << c.summary();
}

TEST(Tracker, ValidateRejectsJumpsResidualsAndLowOverlap) {
  DepthTracker tracker(TrackerOptions{});
  IcpResult r;
  r.valid = true;
  r.inlier_share = 0.8;
  r.rms_m = 0.004;
  EXPECT_EQ(tracker.validate(r, Eigen::Isometry3d::Identity()), "");
  r.T_ref_cur.translation() = Eigen::Vector3d(0.2, 0, 0);
  EXPECT_NE(tracker.validate(r, Eigen::Isometry3d::Identity()).find("jump"), std::string::npos);
  EXPECT_EQ(tracker.validate(r, r.T_ref_cur), "");  // the same motion was predicted
  r.rms_m = 0.05;
  EXPECT_NE(tracker.validate(r, r.T_ref_cur).find("rms"), std::string::npos);
  r.rms_m = 0.004;
  r.inlier_share = 0.1;
  EXPECT_NE(tracker.validate(r, r.T_ref_cur).find("inlier share"), std::string::npos);
  r.valid = false;
  r.status = "degenerate geometry";
  EXPECT_EQ(tracker.validate(r, r.T_ref_cur), "degenerate geometry");
  const TrackerCounts& c = tracker.counts();
  EXPECT_EQ(c.rejected_jump, 1);
  EXPECT_EQ(c.rejected_rms, 1);
  EXPECT_EQ(c.rejected_inliers, 1);
  EXPECT_EQ(c.rejected_icp, 1);
}

TEST(Tracker, RelativePoseOfTheFirstAndOfLaterFrames) {
  const test::BoxScene scene;
  const auto k = test::vga();
  DepthTracker tracker(TrackerOptions{});  // reference keyframe
  EXPECT_TRUE(tracker.first());
  const TrackResult r0 = tracker.track(test::render_depth(scene, path(0), k), k, path(0));
  EXPECT_FALSE(tracker.first());
  const RelativePose rel0 = relative_pose(r0, 5, 5);
  EXPECT_FALSE(rel0.valid);
  EXPECT_EQ(rel0.status, "first frame");
  EXPECT_TRUE(rel0.T_ref_cur.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_LT((r0.T_world_camera.translation() - path(0).translation()).norm(), 1e-12);  // the anchor
  const TrackResult r1 = tracker.track(test::render_depth(scene, path(1), k), k, path(0));
  const RelativePose rel1 = relative_pose(r1, 5, 6);
  ASSERT_TRUE(rel1.valid) << rel1.status;
  EXPECT_EQ(rel1.status, "ok");
  EXPECT_EQ(rel1.ref_seq, 5u);
  EXPECT_EQ(rel1.cur_seq, 6u);
  EXPECT_GT(rel1.inliers, 0);
  const Eigen::Isometry3d truth = path(0).inverse() * path(1);
  EXPECT_LT((rel1.T_ref_cur.translation() - truth.translation()).norm(), 1e-3);
  // The motion is kept on SO(3) (Isometry3d::inverse assumes it).
  EXPECT_LT(
      (rel1.T_ref_cur.linear() * rel1.T_ref_cur.linear().transpose() - Eigen::Matrix3d::Identity()).norm(),
      1e-12);
}

TEST(Tracker, InformationMovesWithTheReferenceFrame) {
  // xi^T Lambda xi is invariant when the perturbation moves from T_a_c to T_b_a T_a_c:
  // T_b_a exp(xi) T_a_c = exp(xi') T_b_a T_a_c with xi' = Ad(T_b_a) xi (first order).
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
  const Eigen::Matrix<double, 6, 6> info = a * a.transpose() + Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Isometry3d T_b_a = test::pose(0.3, -0.2, 0.5, 0.4, -0.1, 0.25);
  const Eigen::Matrix<double, 6, 6> moved = move_information(info, T_b_a);
  Eigen::Matrix<double, 6, 1> xi;
  xi << 1e-4, -2e-4, 1.5e-4, 3e-4, 1e-4, -2e-4;
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = Eigen::AngleAxisd(xi.head<3>().norm(), xi.head<3>().normalized()).toRotationMatrix();
  E.translation() = xi.tail<3>();
  const Eigen::Isometry3d E_b = T_b_a * E * T_b_a.inverse();
  Eigen::Matrix<double, 6, 1> xi_b;
  const Eigen::AngleAxisd w(E_b.linear());
  xi_b.head<3>() = w.angle() * w.axis();
  xi_b.tail<3>() = E_b.translation();
  const double q = xi.dot(info * xi), q_b = xi_b.dot(moved * xi_b);
  EXPECT_NEAR(q_b, q, 1e-3 * q);
  EXPECT_TRUE(move_information(info, Eigen::Isometry3d::Identity()).isApprox(info));
}

TEST(Tracker, RelativePoseCarriesTheInformationOfEachReference) {
  const test::BoxScene scene;
  const auto k = test::vga();
  for (const auto ref : {TrackReference::kFrame, TrackReference::kKeyframe, TrackReference::kModel}) {
    TrackerOptions o;
    o.reference = ref;
    DepthTracker tracker(o);
    RelativePose rel;
    TrackResult r;
    for (int i = 0; i < 4; ++i) {
      r = tracker.track(test::render_depth(scene, path(i), k), k, path(0));
      rel = relative_pose(r, static_cast<std::uint64_t>(i ? i - 1 : 0), static_cast<std::uint64_t>(i));
    }
    ASSERT_TRUE(rel.valid) << track_reference_name(ref) << ": " << rel.status;
    // Positive definite (the box room constrains all six directions).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(rel.information);
    EXPECT_GT(es.eigenvalues()[0], 0.0) << track_reference_name(ref);
    // The ICP's system moved from its reference (previous frame, keyframe, prediction)
    // to the previous frame: unchanged for frame-to-frame, close for the nearby others.
    if (ref == TrackReference::kFrame) {
      EXPECT_TRUE(rel.information.isApprox(r.icp.information));
    } else {
      EXPECT_FALSE(rel.information.isApprox(r.icp.information, 1e-12)) << track_reference_name(ref);
      EXPECT_NEAR(rel.information.trace(), r.icp.information.trace(), 0.2 * r.icp.information.trace())
          << track_reference_name(ref);
    }
  }
}

TEST(Tracker, KeyframeRotationLimitInDegrees) {
  // A pure rotation of 2 deg per frame about the optical axis: with a 3 deg limit a new
  // keyframe comes every second frame, with 10 deg none in 4 frames.
  const test::BoxScene scene;
  const auto k = test::vga();
  for (const double limit_deg : {3.0, 10.0}) {
    TrackerOptions o;
    o.keyframe_rotation_deg = limit_deg;
    o.keyframe_translation_m = 10;
    o.keyframe_min_inlier_share = 0;
    DepthTracker tracker(o);
    for (int i = 0; i < 5; ++i) {
      const Eigen::Isometry3d T = test::pose(0, 0, 2.0 * M_PI / 180 * i, 0, 0, -0.5);
      const TrackResult r =
          tracker.track(test::render_depth(scene, T, k), k, test::pose(0, 0, 0, 0, 0, -0.5));
      ASSERT_TRUE(r.valid) << r.status;
    }
    EXPECT_EQ(tracker.counts().keyframes, limit_deg < 5 ? 3 : 1) << limit_deg;
  }
}

TEST(Tracker, MethodAndReferenceNames) {
  const auto refs = track_reference_names();
  ASSERT_EQ(refs.size(), 3u);
  EXPECT_EQ(refs[1].first, "keyframe");
  EXPECT_EQ(refs[1].second, TrackReference::kKeyframe);
  EXPECT_EQ(track_method_names()[1].first, "gicp");
  EXPECT_EQ(robust_kernel_names()[0].second, RobustKernel::kHuber);  // the default first
  DepthTracker tracker(TrackerOptions{});
  EXPECT_EQ(tracker.summary().rfind("tracking summary (reference keyframe): frames 0", 0), 0u)
      << tracker.summary();
  EXPECT_EQ(tracker.counts().fallbacks(), 0);
}

TEST(Tracker, GicpMethodUsesOneLevelAndItsOwnResidualGate) {
  TrackerOptions o;
  o.method = TrackMethod::kGicp;
  o.max_rms_m = 0.02;
  o.gicp.max_correspondence_m = 0.1;
#ifdef RGBDFLOW_HAVE_PCL
  DepthTracker tracker(o);
  EXPECT_EQ(tracker.options().icp.levels, 1);
  EXPECT_DOUBLE_EQ(tracker.options().max_rms_m, 0.1);
  EXPECT_TRUE(static_cast<bool>(tracker.options().align));
  const test::BoxScene scene;
  const auto k = test::vga();
  tracker.track(test::render_depth(scene, path(0), k), k, path(0));
  const TrackResult r = tracker.track(test::render_depth(scene, path(1), k), k, path(0));
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT((r.T_world_camera.translation() - path(1).translation()).norm(), 0.005);
#else
  EXPECT_THROW(DepthTracker{o}, std::invalid_argument);
#endif
  o.reference = TrackReference::kModel;
  EXPECT_THROW(DepthTracker{o}, std::invalid_argument);
}

}  // namespace
}  // namespace rgbdflow::mapping
