// Node tests of synthetic_rgbd through its real plugin (rgbdflow::Harness).
#include <gtest/gtest.h>

#include <cmath>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/scene.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::RgbdFrame;
using rgbdflow::SyntheticTruth;

TEST(SyntheticRgbdNode, EmitsFramesWithExactGroundTruth) {
  Harness h("synthetic_rgbd", {{"scene", std::string("corridor")},
                               {"frames", std::int64_t{4}},
                               {"start", std::int64_t{1}},
                               {"fps", 10.0},
                               {"blur_share", 1.0}});
  h.run();
  EXPECT_TRUE(h.finished());
  const auto& packets = h.packets("frame");
  ASSERT_EQ(packets.size(), 3u);  // frames 1..3 of 4
  rgbdflow::synth::SequenceOptions so;
  so.kind = rgbdflow::synth::SceneKind::kCorridor;
  so.frames = 4;
  const rgbdflow::synth::Sequence seq(so);
  for (std::size_t k = 0; k < packets.size(); ++k) {
    const auto f = packets[k].as<RgbdFrame>();
    ASSERT_TRUE(f);
    const std::uint64_t i = k + 1;
    EXPECT_EQ(packets[k].header().seq, i);
    EXPECT_EQ(packets[k].header().stamp_ns, static_cast<std::int64_t>(i) * 100'000'000);
    EXPECT_EQ(packets[k].header().frame_id, "camera");
    EXPECT_EQ(f->index, i);
    EXPECT_EQ(f->depth.type(), CV_32FC1);
    EXPECT_EQ(f->color.type(), CV_8UC3);
    EXPECT_EQ(f->depth.size(), cv::Size(640, 480));
    EXPECT_EQ(f->depth_camera.fx, 525.0);
    EXPECT_NEAR(f->T_color_depth.translation().x(), -0.025, 1e-12);
    ASSERT_TRUE(f->T_world_camera_gt.has_value());
    EXPECT_LT((f->T_world_camera_gt->matrix() - seq.T_world_camera(static_cast<int>(i)).matrix()).norm(),
              1e-12);
    double max_depth = 0;
    cv::minMaxLoc(f->depth, nullptr, &max_depth);
    EXPECT_GT(max_depth, 1.0);
    EXPECT_LE(max_depth, 3.0);
  }
  const auto truth = h.outputs<SyntheticTruth>("truth");
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_TRUE(truth[0]->blurred);
  EXPECT_TRUE(truth[0]->boxes.empty());
}

// path_frames 0: a short run is the first frames of the standard 300-frame corridor
// (same poses, same speed); the default (-1) resamples the whole path to `frames`.
TEST(SyntheticRgbdNode, PathFramesKeepsTheStandardPath) {
  rgbdflow::synth::SequenceOptions so;
  so.kind = rgbdflow::synth::SceneKind::kCorridor;
  const rgbdflow::synth::Sequence standard(so);
  ASSERT_EQ(standard.frames(), 300);
  for (const std::int64_t path : {std::int64_t{0}, std::int64_t{-1}}) {
    Harness h("synthetic_rgbd", {{"scene", std::string("corridor")},
                                 {"frames", std::int64_t{3}},
                                 {"path_frames", path},
                                 {"width", std::int64_t{64}},
                                 {"height", std::int64_t{48}},
                                 {"color_width", std::int64_t{64}},
                                 {"color_height", std::int64_t{48}}});
    h.run();
    const auto frames = h.outputs<RgbdFrame>("frame");
    ASSERT_EQ(frames.size(), 3u);
    const Eigen::Isometry3d last = *frames[2]->T_world_camera_gt;
    if (path == 0)
      EXPECT_LT((last.matrix() - standard.T_world_camera(2).matrix()).norm(), 1e-12);
    else
      EXPECT_NEAR(last.translation().x(), 26.5, 1e-9);  // the path's end
  }
}

// max_frames N: the first N frames of the very sequence the same parameters give
// without it (same poses, same pixels, same seq and stamps), `frames` unchanged.
TEST(SyntheticRgbdNode, MaxFramesIsAPrefixOfTheFullRun) {
  const std::map<std::string, rgbdflow::ParamValue> common{
      {"scene", std::string("corridor")}, {"start", std::int64_t{2}},
      {"width", std::int64_t{64}},        {"height", std::int64_t{48}},
      {"color_width", std::int64_t{64}},  {"color_height", std::int64_t{48}},
      {"frames", std::int64_t{12}}};
  Harness full("synthetic_rgbd", common);
  full.run();
  auto limited_params = common;
  limited_params["max_frames"] = std::int64_t{4};
  Harness limited("synthetic_rgbd", limited_params);
  limited.run();
  EXPECT_TRUE(limited.finished());
  const auto a = full.packets("frame");
  const auto b = limited.packets("frame");
  ASSERT_EQ(a.size(), 10u);  // frames 2..11
  ASSERT_EQ(b.size(), 4u);   // frames 2..5
  for (std::size_t k = 0; k < b.size(); ++k) {
    EXPECT_EQ(b[k].header().seq, a[k].header().seq);
    EXPECT_EQ(b[k].header().stamp_ns, a[k].header().stamp_ns);
    const auto fa = a[k].as<RgbdFrame>();
    const auto fb = b[k].as<RgbdFrame>();
    EXPECT_LT((fa->T_world_camera_gt->matrix() - fb->T_world_camera_gt->matrix()).norm(), 1e-15);
    EXPECT_EQ(cv::norm(fa->depth, fb->depth, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(fa->color, fb->color, cv::NORM_INF), 0.0);
  }
}

TEST(SyntheticRgbdNode, BoxesSceneReportsTruth) {
  Harness h("synthetic_rgbd", {{"scene", std::string("boxes")},
                               {"frames", std::int64_t{40}},
                               {"start", std::int64_t{28}},
                               {"camera_height_m", 0.5},
                               {"width", std::int64_t{640}},
                               {"height", std::int64_t{360}},
                               {"color_width", std::int64_t{960}},
                               {"color_height", std::int64_t{540}}});
  h.run();
  const auto frames = h.outputs<RgbdFrame>("frame");
  const auto truth = h.outputs<SyntheticTruth>("truth");
  ASSERT_EQ(frames.size(), 12u);
  ASSERT_EQ(truth.size(), 12u);
  EXPECT_EQ(frames[0]->depth.size(), cv::Size(640, 360));
  EXPECT_EQ(frames[0]->color.size(), cv::Size(960, 540));
  EXPECT_NEAR(frames[0]->depth_camera.fx, 320.0, 1e-9);  // same field of view as 1280x720
  // Frame 28 is in the still phase (frames 20..49) of box 0; the camera looks down at
  // its top: depth at the image centre region is camera height - box height (+ noise).
  ASSERT_EQ(truth[0]->boxes.size(), 1u);
  const auto& b = truth[0]->boxes[0];
  EXPECT_TRUE(b.stationary);
  EXPECT_TRUE(b.fully_visible);
  EXPECT_GT(b.size_m.x(), 0.0);
  EXPECT_GE(b.size_m.x(), b.size_m.y());
  EXPECT_EQ(truth[0]->platform_plane, Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_EQ(b.event, "single");
  EXPECT_TRUE(b.is_box);
  const Eigen::Vector3d top = b.T_world_box * Eigen::Vector3d(0, 0, 0.5 * b.size_m.z());
  const Eigen::Vector3d q = frames[0]->T_world_camera_gt->inverse() * top;
  const Eigen::Vector2d px = frames[0]->depth_camera.project(q);
  const float z = frames[0]->depth.at<float>(static_cast<int>(std::lround(px.y())),
                                             static_cast<int>(std::lround(px.x())));
  EXPECT_NEAR(z, 0.5 - b.size_m.z(), 0.003);
}

TEST(SyntheticRgbdNode, RejectsUnknownScene) {
  try {
    Harness h("synthetic_rgbd", {{"scene", std::string("kitchen")}});
    FAIL() << "an unknown scene was accepted";
  } catch (const rgbdflow::GraphError& e) {
    EXPECT_NE(std::string(e.what()).find("scene"), std::string::npos) << e.what();
  }
}

}  // namespace
