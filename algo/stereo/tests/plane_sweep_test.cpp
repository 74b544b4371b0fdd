// Algorithm tests of the plane-sweep stereo (algo/stereo): a textured plane at a
// known distance rendered by the synthetic renderer from two known poses, an untextured
// region, a baseline too small for the wanted depth, and the keyframe policy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rgbdflow/stereo/keyframes.hpp"
#include "rgbdflow/stereo/plane_sweep.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace {

using namespace rgbdflow;

synth::SensorOptions sensor() {
  synth::SensorOptions o = synth::default_sensor(synth::SceneKind::kRoom);
  o.light_strength = 0.0;  // flat shading: an untextured face is truly uniform
  return o;
}

/// A frontal rectangle at depth z (world = first camera frame: x right, y down, z ahead),
/// covering x in [x0, x1].
synth::Face frontal(double z, double x0, double x1, int material) {
  synth::Face f;
  f.center = Eigen::Vector3d(0.5 * (x0 + x1), 0, z);
  f.normal = Eigen::Vector3d(0, 0, -1);
  f.axis_u = Eigen::Vector3d(1, 0, 0);
  f.axis_v = f.normal.cross(f.axis_u);
  f.half_u = 0.5 * (x1 - x0);
  f.half_v = 6.0;
  f.material = material;
  return f;
}

stereo::View view(synth::Renderer& r, const synth::Scene& s, const Eigen::Isometry3d& T, std::uint64_t i) {
  const rgbdflow::PinholeCamera& c = r.options().color_camera;
  stereo::View v;
  // The renderer places the depth camera; colour = depth here (identity extrinsics).
  v.image = r.render(s, T, i).color;
  v.camera = {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
  v.T_world_camera = T;
  return v;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

struct PlaneFigures {
  std::int64_t plane_pixels = 0, valid = 0, within_1pct = 0;
  double max_rel_err = 0, median_rel_err = 0, mean_rel_err = 0;
};

/// Depth errors of the valid pixels that see x in [x0, x1] of the frontal plane at z.
PlaneFigures measure(const stereo::SweepResult& r, double z, double x0, double x1) {
  PlaneFigures f;
  std::vector<double> errs;
  for (int v = 0; v < r.depth.rows; ++v)
    for (int u = 0; u < r.depth.cols; ++u) {
      const double x = (u - r.camera.cx) / r.camera.fx * z;
      if (x < x0 + 0.2 || x > x1 - 0.2) continue;  // keep clear of the edge between regions
      ++f.plane_pixels;
      const float d = r.depth.at<float>(v, u);
      if (d <= 0) continue;
      ++f.valid;
      const double e = std::abs(d - z) / z;
      errs.push_back(e);
      f.max_rel_err = std::max(f.max_rel_err, e);
      if (e <= 0.01) ++f.within_1pct;
    }
  for (double e : errs) f.mean_rel_err += e / static_cast<double>(errs.size());
  if (!errs.empty()) {
    std::nth_element(errs.begin(), errs.begin() + static_cast<long>(errs.size() / 2), errs.end());
    f.median_rel_err = errs[errs.size() / 2];
  }
  return f;
}

TEST(PlaneSweep, TexturedPlaneAtFiveMetresWithinOnePercent) {
  synth::Scene s;
  synth::Material textured;  // defaults: contrast 0.8, 3 mm texels with coarser octaves
  s.materials = {textured};
  s.faces.push_back(frontal(5.0, -6.0, 6.0, 0));
  synth::Renderer r(sensor());
  // Reference at the origin; the other view 0.8 m to the side and 0.5 m back.
  const stereo::View ref = view(r, s, at(0, 0, 0), 0);
  const stereo::View src = view(r, s, at(0.8, 0.05, -0.5), 1);
  const stereo::SweepOptions o;  // the defaults: planes from 2.5 to 8 m
  const stereo::SweepResult res = stereo::plane_sweep(ref, src, o);
  ASSERT_TRUE(res.ok) << res.status;
  EXPECT_NEAR(res.baseline_m, std::sqrt(0.8 * 0.8 + 0.05 * 0.05 + 0.25), 1e-9);
  const PlaneFigures f = measure(res, 5.0, -6.0, 6.0);
  ASSERT_GT(f.plane_pixels, 50000);
  // dense: most of the plane has a depth (the left strip is not seen by the other view)
  EXPECT_GT(static_cast<double>(f.valid) / f.plane_pixels, 0.6) << f.valid << " / " << f.plane_pixels;
  // within 1 % of the range: on average and for all but a few pixels (98.6 % when
  // written; the rest 1-5 %, at high confidence), and no gross error
  EXPECT_LT(f.mean_rel_err, 0.01 / 3);
  EXPECT_LT(f.median_rel_err, 0.003);
  EXPECT_GE(static_cast<double>(f.within_1pct) / f.valid, 0.98) << "max error " << f.max_rel_err;
  EXPECT_LT(f.max_rel_err, 0.05);
  // every valid pixel carries a positive sigma_z and confidence
  for (int v = 0; v < res.depth.rows; ++v)
    for (int u = 0; u < res.depth.cols; ++u)
      if (res.depth.at<float>(v, u) > 0) {
        ASSERT_GT(res.sigma_m.at<float>(v, u), 0.0f);
        ASSERT_GT(res.confidence.at<float>(v, u), 0.0f);
        // sigma_z ~ z^2 sigma_px / (f b) for the lateral part of the baseline: mm to cm
        ASSERT_LT(res.sigma_m.at<float>(v, u), 0.02f * 5.0f);
      }
}

TEST(PlaneSweep, UntexturedRegionHasLowConfidenceNotWrongDepth) {
  synth::Scene s;
  synth::Material textured, flat;
  flat.contrast = 0.0f;
  flat.tint = 0.0f;
  s.materials = {textured, flat};
  s.faces.push_back(frontal(5.0, -6.0, 0.0, 0));  // left half textured
  s.faces.push_back(frontal(5.0, 0.0, 6.0, 1));   // right half uniform
  synth::Renderer r(sensor());
  const stereo::View ref = view(r, s, at(0, 0, 0), 0);
  const stereo::View src = view(r, s, at(0.8, 0.05, -0.5), 1);
  const stereo::SweepResult res = stereo::plane_sweep(ref, src, {});
  ASSERT_TRUE(res.ok) << res.status;
  const PlaneFigures tex = measure(res, 5.0, -6.0, 0.0);
  const PlaneFigures flat_f = measure(res, 5.0, 0.0, 6.0);
  ASSERT_GT(flat_f.plane_pixels, 20000);
  EXPECT_GT(static_cast<double>(tex.valid) / tex.plane_pixels, 0.5);
  // the uniform half: (almost) no depth, and whatever is there is not wrong
  EXPECT_LT(static_cast<double>(flat_f.valid) / flat_f.plane_pixels, 0.01) << flat_f.valid;
  EXPECT_LE(flat_f.max_rel_err, 0.01);
  EXPECT_GT(res.low_texture, flat_f.plane_pixels / 2);
  // confidence is 0 wherever there is no depth
  double conf_flat = 0;
  for (int v = 0; v < res.depth.rows; ++v)
    for (int u = static_cast<int>(res.camera.cx + res.camera.fx * 0.2 / 5.0); u < res.depth.cols; ++u)
      conf_flat = std::max(conf_flat, static_cast<double>(res.confidence.at<float>(v, u)) *
                                          (res.depth.at<float>(v, u) > 0 ? 0.0 : 1.0));
  EXPECT_EQ(conf_flat, 0.0);
}

TEST(PlaneSweep, PixelsTheSensorMeasuredAreLeftToIt) {
  // Left: a textured wall at 1.5 m (inside the sensor's range, nearer than the nearest
  // plane); right: a textured wall at 5 m. The sensor's depth of both views (exact,
  // limited to 3 m) leaves the near wall to the sensor; the far one keeps its depth.
  synth::Scene s;
  s.materials = {synth::Material{}};
  s.faces.push_back(frontal(1.5, -3.0, 0.0, 0));
  s.faces.push_back(frontal(5.0, 0.5, 6.0, 0));
  synth::Renderer r(sensor());
  stereo::View ref = view(r, s, at(0, 0, 0), 0);
  stereo::View src = view(r, s, at(0.8, 0.05, -0.5), 1);
  for (stereo::View* v : {&ref, &src}) {
    cv::Mat d = r.exact_depth(s, v->camera, v->T_world_camera);
    d.setTo(0.0f, d > 3.0f);  // the sensor's range
    v->sensor_depth = d;
    v->sensor_camera = v->camera;
  }
  const stereo::SweepResult res = stereo::plane_sweep(ref, src, {});
  ASSERT_TRUE(res.ok) << res.status;
  EXPECT_GT(res.sensor_covered, res.pixels / 5);
  // no stereo depth where the near wall is seen (it lies left of x = 0, i.e. u < cx)
  std::int64_t near_depth = 0;
  for (int v = 0; v < res.depth.rows; ++v)
    for (int u = 0; u < static_cast<int>(res.camera.cx) - 2; ++u) near_depth += res.depth.at<float>(v, u) > 0;
  EXPECT_EQ(near_depth, 0);
  // the far wall: depth within 1 % as without the sensor
  const PlaneFigures far = measure(res, 5.0, 0.5, 6.0);
  EXPECT_GT(static_cast<double>(far.valid) / far.plane_pixels, 0.4) << far.valid << " / " << far.plane_pixels;
  EXPECT_GE(static_cast<double>(far.within_1pct) / far.valid, 0.97) << "max error " << far.max_rel_err;
  // skip_sensor_pixels off: the sensor depth is ignored
  stereo::SweepOptions o;
  o.skip_sensor_pixels = false;
  EXPECT_EQ(stereo::plane_sweep(ref, src, o).sensor_covered, 0);
}

TEST(PlaneSweep, TooSmallBaselineIsRefusedWithAReason) {
  synth::Scene s;
  s.materials = {synth::Material{}};
  s.faces.push_back(frontal(5.0, -6.0, 6.0, 0));
  synth::Renderer r(sensor());
  const stereo::View ref = view(r, s, at(0, 0, 0), 0);
  const stereo::View src = view(r, s, at(0.05, 0, 0), 1);
  stereo::SweepOptions o;
  o.max_depth_m = 8.0;
  const stereo::SweepResult res = stereo::plane_sweep(ref, src, o);
  EXPECT_FALSE(res.ok);
  EXPECT_TRUE(res.depth.empty());
  EXPECT_NE(res.status.find("baseline 0.050 m too small"), std::string::npos) << res.status;
  EXPECT_NEAR(res.needed_baseline_m, stereo::needed_baseline_m(o, res.camera.fx), 1e-12);
  EXPECT_GT(res.needed_baseline_m, 0.05);
  // the same pair is accepted when less depth is wanted
  o.max_depth_m = 0.05 * o.max_rel_sigma * res.camera.fx / o.match_sigma_px * 0.99;
  o.min_depth_m = o.max_depth_m / 4;
  EXPECT_TRUE(stereo::plane_sweep(ref, src, o).ok);
}

TEST(StereoKeyframes, KeyframesByStepAndPartnersByBaseline) {
  stereo::KeyframeOptions o;
  o.keyframe_step_m = 0.25;  // 0.1 m frames: every third is a keyframe (0.3 m apart)
  o.min_baseline_m = 1.0;
  o.max_baseline_m = 2.0;
  stereo::KeyframeBuffer<int> kf(o);
  int keyframes = 0, pairs = 0;
  for (int i = 0; i < 60; ++i) {  // 0.1 m per frame along z
    const auto d = kf.add(static_cast<std::uint64_t>(i), at(0, 0, 0.1 * i), i);
    keyframes += d.keyframe;
    if (d.partner) {
      ++pairs;
      const double b = 0.1 * (i - d.partner->payload);
      EXPECT_GE(b, 1.0 - 1e-9);
      EXPECT_LE(b, 2.0 + 1e-9);
      EXPECT_NEAR(b, 1.2, 1e-9);  // the most recent one that qualifies (4 keyframes back)
    }
  }
  EXPECT_EQ(keyframes, 20);  // every third frame
  EXPECT_EQ(pairs, 16);      // from the 5th keyframe (1.2 m) on
  // a turned camera gets no partner beyond max_angle_deg
  Eigen::Isometry3d turned = at(0, 0, 10);
  turned.linear() = Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto d = kf.add(100, turned, 100);
  EXPECT_TRUE(d.keyframe);
  EXPECT_FALSE(d.partner);
}

}  // namespace
