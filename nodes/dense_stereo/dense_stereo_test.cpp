// Node tests of dense_stereo through its real plugin (rgbdflow::Harness): keyframe pairs
// from a posed stream of synthetic frames, refused pairs with their reason.
#include <gtest/gtest.h>

#include <cmath>

#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rgbdflow {
namespace {

Header hdr(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'333'333;
  return h;
}

/// A textured frontal wall at z = 5 m (world = the first camera: x right, y down, z ahead)
/// and a textured floor-like plane at 2 m in the lower part of the view.
synth::Scene wall_scene() {
  synth::Scene s;
  s.materials = {synth::Material{}};
  synth::Face f;
  f.center = Eigen::Vector3d(0, 0, 5.0);
  f.normal = Eigen::Vector3d(0, 0, -1);
  f.axis_u = Eigen::Vector3d(1, 0, 0);
  f.axis_v = f.normal.cross(f.axis_u);
  f.half_u = f.half_v = 8.0;
  s.faces.push_back(f);
  return s;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

struct Frames {
  synth::Renderer renderer{synth::default_sensor(synth::SceneKind::kRoom)};
  synth::Scene scene = wall_scene();
  RgbdFrame frame(const Eigen::Isometry3d& T, std::uint64_t i) {
    const synth::SensorOptions& o = renderer.options();
    const synth::RenderedFrame r = renderer.render(scene, T, i);
    RgbdFrame f;
    f.color = r.color;
    f.depth = r.depth;  // the wall is beyond the 3 m range: no sensor depth
    const auto& c = o.color_camera;
    const auto& d = o.depth_camera;
    f.color_camera = {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
    f.depth_camera = {d.width, d.height, d.fx, d.fy, d.cx, d.cy};
    f.T_color_depth = o.T_color_depth;
    f.T_world_camera_gt = T;
    f.index = i;
    return f;
  }
};

/// Frames 0..n-1 of a walk to the right, step_m apart, with their exact poses.
void push_walk(Harness& h, Frames& fr, std::uint64_t n, double step_m) {
  for (std::uint64_t i = 0; i < n; ++i) {
    const Eigen::Isometry3d T = at(step_m * static_cast<double>(i), 0, 0);
    h.push("frame", fr.frame(T, i), hdr(i));
    PoseStamped p;
    p.T_world_camera = T;
    h.push("pose", p, hdr(i));
  }
}

TEST(DenseStereoNode, EmitsMetricDepthForKeyframePairs) {
  Harness h("dense_stereo", {{"refine", false},  // the sweep alone (exact poses)
                             {"keyframe_step_m", 0.25},
                             {"min_baseline_m", 0.5},
                             {"max_baseline_m", 1.5},
                             {"min_depth_m", 2.5},
                             {"max_depth_m", 8.0}});
  Frames fr;
  // 0.1 m per frame to the right: keyframes 0, 3, 6, 9; pairs (6, 0), (9, 3)
  for (std::uint64_t i = 0; i < 10; ++i) {
    const Eigen::Isometry3d T = at(0.1 * static_cast<double>(i), 0, 0);
    h.push("frame", fr.frame(T, i), hdr(i));
    PoseStamped p;
    p.T_world_camera = T;
    p.valid = i != 4;  // an invalid pose is skipped
    h.push("pose", p, hdr(i));
  }
  h.run();
  EXPECT_TRUE(h.warnings().empty());
  const auto out = h.outputs<StereoDepth>("depth");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(h.packets("depth")[0].header().seq, 6u);
  EXPECT_EQ(out[0]->ref_seq, 6u);
  EXPECT_EQ(out[0]->src_seq, 0u);
  EXPECT_EQ(out[1]->ref_seq, 9u);
  EXPECT_EQ(out[1]->src_seq, 3u);
  for (const auto& d : out) {
    EXPECT_NEAR(d->baseline_m, 0.6, 1e-9);
    EXPECT_EQ(d->camera.width, 320);
    EXPECT_EQ(d->depth.cols, 320);
    EXPECT_EQ(d->color.cols, 320);
    // the colour camera pose: depth pose composed with the extrinsics
    const Eigen::Isometry3d T_wc = at(0.1 * static_cast<double>(d->ref_seq), 0, 0) *
                                   synth::default_sensor(synth::SceneKind::kRoom).T_color_depth.inverse();
    EXPECT_LT((d->T_world_camera.translation() - T_wc.translation()).norm(), 1e-9);
    // the wall is at world z = 5: depth in the colour camera = 5 - its z offset
    const double z_true = 5.0 - T_wc.translation().z();
    std::int64_t valid = 0, good = 0;
    for (int v = 0; v < d->depth.rows; ++v)
      for (int u = 0; u < d->depth.cols; ++u)
        if (const float z = d->depth.at<float>(v, u); z > 0) {
          ++valid;
          good += std::abs(z - z_true) <= 0.01 * z_true;
        }
    EXPECT_GT(valid, 320 * 240 / 2);
    EXPECT_GT(static_cast<double>(good) / valid, 0.98);
  }
}

TEST(DenseStereoNode, RefusedPairIsWarnedWithTheReason) {
  Harness h("dense_stereo", {{"keyframe_step_m", 0.02}, {"min_baseline_m", 0.04}, {"max_depth_m", 8.0}});
  Frames fr;
  push_walk(h, fr, 3, 0.02);
  h.run();
  EXPECT_TRUE(h.outputs<StereoDepth>("depth").empty());
  ASSERT_EQ(h.warnings().size(), 1u);
  EXPECT_NE(h.warnings()[0].find("keyframe 2 with 0: refused, baseline 0.040 m too small"), std::string::npos)
      << h.warnings()[0];
}

TEST(DenseStereoNode, GivenFeaturesChooseTheKeyframesAndRefineThePairs) {
  Harness h("dense_stereo", {{"keyframe_step_m", 0.25},
                             {"min_baseline_m", 0.5},
                             {"max_baseline_m", 1.5},
                             {"min_depth_m", 2.5},
                             {"max_depth_m", 8.0}});
  Frames fr;
  const colour::SiftDetector sift({});
  // 0.1 m per frame; features on even frames only (sift's stride 2): keyframes 0, 4, 8; pair
  // (8, 0). Frame 8's given pose is turned 0.2 deg about the vertical (a pose graph's error).
  for (std::uint64_t i = 0; i < 10; ++i) {
    const Eigen::Isometry3d T_true = at(0.1 * static_cast<double>(i), 0, 0);
    Eigen::Isometry3d T = T_true;
    if (i == 8) T.linear() = Eigen::AngleAxisd(0.2 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const RgbdFrame f = fr.frame(T_true, i);
    Features ft;
    ft.detected = i % 2 == 0;
    if (ft.detected) {
      const colour::SiftResult s = sift.detect(f.color);
      ft.keypoints = s.keypoints;
      ft.descriptors = s.descriptors;
    }
    ft.camera = f.color_camera;
    h.push("frame", f, hdr(i));
    PoseStamped p;
    p.T_world_camera = T;
    h.push("pose", p, hdr(i));
    h.push("features", ft, hdr(i));
  }
  h.run();
  EXPECT_TRUE(h.warnings().empty()) << h.warnings().front();
  const auto out = h.outputs<StereoDepth>("depth");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]->ref_seq, 8u);
  EXPECT_EQ(out[0]->src_seq, 0u);
  EXPECT_TRUE(out[0]->refined);
  EXPECT_GT(out[0]->refine_inliers, 40);
  EXPECT_NEAR(out[0]->refine_rotation_deg, 0.2, 0.05);  // the error taken out
}

TEST(DenseStereoNode, APairThatCannotBeRefinedIsSweptAtTheGivenPosesAndWarned) {
  // 50 keypoints per image and 1000 inliers asked: never enough
  Harness h("dense_stereo", {{"keyframe_step_m", 0.25},
                             {"min_baseline_m", 0.5},
                             {"max_baseline_m", 1.5},
                             {"refine_features", std::int64_t{50}},
                             {"refine_min_inliers", std::int64_t{1000}}});
  Frames fr;
  push_walk(h, fr, 7, 0.1);
  h.run();
  const auto out = h.outputs<StereoDepth>("depth");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(out[0]->refined);
  ASSERT_EQ(h.warnings().size(), 1u);
  EXPECT_NE(h.warnings()[0].find("keyframe 6 with 0: swept at the given poses, not refined: "),
            std::string::npos)
      << h.warnings()[0];
}

TEST(DenseStereoNode, EvenWindowIsRejected) {
  EXPECT_ANY_THROW(Harness("dense_stereo", {{"window_px", std::int64_t{6}}}));
}

}  // namespace
}  // namespace rgbdflow
