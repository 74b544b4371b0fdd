// Algorithm tests of the stereo pair's pose refinement (algo/stereo): two keyframes of
// the synthetic corridor 1.8 m apart, their relative pose perturbed as a pose graph's
// error, refined from the images: the sweep's far-field depth is then as good as at the
// true poses; refusals with their reason.
#include <gtest/gtest.h>

#include <cmath>

#include "rgbdflow/stereo/pair_refine.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace {

using namespace rgbdflow;

synth::SequenceOptions corridor() {
  synth::SequenceOptions o;
  o.kind = synth::SceneKind::kCorridor;
  return o;
}

struct Pair {
  synth::SequenceOptions so = corridor();
  synth::Sequence seq{so};
  synth::Renderer renderer{synth::default_sensor(synth::SceneKind::kCorridor)};
  stereo::View view(int i) {
    const synth::SensorOptions& o = renderer.options();
    const Eigen::Isometry3d T_wd = seq.T_world_camera(i);
    const synth::RenderedFrame r = renderer.render(seq.scene_at(i), T_wd, static_cast<std::uint64_t>(i));
    const auto& c = o.color_camera;
    stereo::View v;
    v.image = r.color;
    v.camera = {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
    v.T_world_camera = T_wd * o.T_color_depth.inverse();
    const auto& d = o.depth_camera;
    v.sensor_depth = r.depth;
    v.sensor_camera = {d.width, d.height, d.fx, d.fy, d.cx, d.cy};
    v.T_camera_sensor = o.T_color_depth;
    return v;
  }
};

/// Turns `T` about its own y axis by deg and moves its centre sideways by `side_m`.
Eigen::Isometry3d perturb(const Eigen::Isometry3d& T, double deg, double side_m) {
  Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
  d.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  d.translation() = Eigen::Vector3d(side_m, 0, 0);
  return T * d;
}

/// Share of the far-field depths (true depth 3-8 m) of a sweep within 1 % of the truth.
double far_within_1pct(Pair& p, const stereo::View& ref, const stereo::SweepResult& r) {
  const cv::Mat truth = p.renderer.exact_depth(p.seq.static_scene(), r.camera, ref.T_world_camera);
  std::int64_t n = 0, good = 0;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u) {
      const double zt = truth.at<float>(v, u), z = r.depth.at<float>(v, u);
      if (!(zt > 3.0 && zt <= 8.0) || !(z > 0)) continue;
      ++n;
      good += std::abs(z - zt) <= 0.01 * zt;
    }
  return n > 0 ? static_cast<double>(good) / static_cast<double>(n) : 0.0;
}

TEST(PairRefine, TheRefinedPairGivesTheDepthOfTheTruePoses) {
  Pair p;
  stereo::View ref = p.view(60), src = p.view(40);  // the corridor walk: 20 frames ~ 1.8 m
  const Eigen::Isometry3d truth = src.T_world_camera;
  ASSERT_GT((ref.T_world_camera.translation() - truth.translation()).norm(), 1.0);
  const double at_truth = far_within_1pct(p, ref, stereo::plane_sweep(ref, src));
  // a pose graph's error between two keyframes: 0.3 deg about the vertical and 5 cm sideways
  src.T_world_camera = perturb(truth, 0.3, 0.05);
  const double perturbed = far_within_1pct(p, ref, stereo::plane_sweep(ref, src));
  ASSERT_GT(at_truth, 0.4);
  ASSERT_LT(perturbed, 0.5 * at_truth);  // the error matters

  stereo::PairRefiner refiner({});
  const stereo::PairRefineResult r = refiner.refine(60, ref, 40, src);
  ASSERT_TRUE(r.refined) << r.status;
  EXPECT_GT(r.inliers, 60);
  EXPECT_LT(r.residual_px, 1.0);
  EXPECT_GT(r.rotation_change_deg, 0.1);
  // the baseline length (the metric scale) and the reference are kept
  EXPECT_NEAR((r.T_world_src.translation() - ref.T_world_camera.translation()).norm(),
              (src.T_world_camera.translation() - ref.T_world_camera.translation()).norm(), 1e-9);
  stereo::View refined = src;
  refined.T_world_camera = r.T_world_src;
  const double after = far_within_1pct(p, ref, stereo::plane_sweep(ref, refined));
  // most of the way back (the rest: SIFT's localisation on the slanted walls of a forward walk)
  EXPECT_GT(after, 0.5 * at_truth) << "true poses " << at_truth << ", perturbed " << perturbed;
  EXPECT_GT(after, 5 * perturbed) << "true poses " << at_truth << ", perturbed " << perturbed;
  EXPECT_GT(r.cpu_ms, 0);
  // the second pair of the same keyframes reuses their features (no detection)
  const stereo::PairRefineResult again = refiner.refine(60, ref, 40, src);
  EXPECT_TRUE(again.T_world_src.isApprox(r.T_world_src, 1e-12));
  EXPECT_LT(again.cpu_ms, r.cpu_ms);
}

TEST(PairRefine, AChangeBeyondTheLimitIsNotAppliedAndSaysWhy) {
  Pair p;
  stereo::View ref = p.view(60), src = p.view(40);
  src.T_world_camera = perturb(src.T_world_camera, 0.6, 0.0);
  stereo::PairRefineOptions o;
  o.max_rotation_deg = 0.2;  // the true correction is 0.6 deg
  stereo::PairRefiner refiner(o);
  const stereo::PairRefineResult r = refiner.refine(60, ref, 40, src);
  EXPECT_FALSE(r.refined);
  EXPECT_NE(r.status.find("more than max_rotation_deg 0.20"), std::string::npos) << r.status;
  EXPECT_TRUE(r.T_world_src.isApprox(src.T_world_camera));  // the given pose, untouched
}

TEST(PairRefine, UntexturedImagesAreNotRefined) {
  stereo::View a, b;
  a.image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  b.image = a.image.clone();
  a.camera = b.camera = {640, 480, 525, 525, 319.5, 239.5};
  b.T_world_camera.translation() = Eigen::Vector3d(1.5, 0, 0);
  stereo::PairRefiner refiner({});
  const stereo::PairRefineResult r = refiner.refine(1, a, 0, b);
  EXPECT_FALSE(r.refined);
  EXPECT_NE(r.status.find("no SIFT keypoints"), std::string::npos) << r.status;
}

TEST(PairRefine, KeyframesAtTheSamePlaceAreNotRefined) {
  Pair p;
  const stereo::View a = p.view(10);
  stereo::PairRefiner refiner({});
  const stereo::PairRefineResult r = refiner.refine(1, a, 0, a);
  EXPECT_FALSE(r.refined);
  EXPECT_NE(r.status.find("same place"), std::string::npos) << r.status;
}

}  // namespace
