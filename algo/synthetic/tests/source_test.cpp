// The synthetic_rgbd frame source on plain types: options resolved against each
// scene's defaults (0 / -1 = the scene's), the frame count, and frame i assembled with
// its exact pose, cameras, stamp and truth.
#include <gtest/gtest.h>

#include "rgbdflow/synthetic/source.hpp"

namespace {

using namespace rgbdflow::synth;

TEST(SyntheticSource, UnsetOptionsTakeTheScenesDefaults) {
  for (const SceneKind kind : {SceneKind::kRoom, SceneKind::kBoxes}) {
    SourceOptions o;
    o.scene = kind;
    const SensorOptions s = sensor_options(o);
    const SensorOptions d = default_sensor(kind);
    EXPECT_EQ(s.depth_camera.width, d.depth_camera.width);
    EXPECT_EQ(s.color_camera.fx, d.color_camera.fx);
    EXPECT_EQ(s.T_color_depth.translation(), d.T_color_depth.translation());
    EXPECT_EQ(s.noise_c0_m, d.noise_c0_m);
    EXPECT_EQ(s.noise_c2, d.noise_c2);
    EXPECT_EQ(s.noise_z0_m, d.noise_z0_m);
    EXPECT_EQ(s.quantisation, d.quantisation);
    // Always the option's: the node's defaults, not the renderer's.
    EXPECT_EQ(s.disparity_step_px, 0.03125);
    EXPECT_EQ(s.depth_max_m, 3.0);
  }
  EXPECT_EQ(sensor_options({}).quantisation, Quantisation::kStep);
  SourceOptions boxes;
  boxes.scene = SceneKind::kBoxes;
  EXPECT_EQ(sensor_options(boxes).quantisation, Quantisation::kDisparity);
  EXPECT_EQ(sensor_options(boxes).depth_camera.width, 1280);
}

TEST(SyntheticSource, SetOptionsOverrideTheScene) {
  SourceOptions o;
  o.scene = SceneKind::kBoxes;
  o.width = 640;  // height unset: the scene's 720, same field of view in x
  o.color_width = 960;
  o.color_height = 540;
  o.baseline_m = 0;
  o.noise_c0_m = 0;
  o.noise_c2 = 0;
  o.quantisation = QuantisationChoice::kNone;
  o.seed = 9;
  o.threads = 2;
  const SensorOptions s = sensor_options(o);
  EXPECT_EQ(s.depth_camera.width, 640);
  EXPECT_EQ(s.depth_camera.height, 720);
  EXPECT_DOUBLE_EQ(s.depth_camera.fx, 320.0);
  EXPECT_DOUBLE_EQ(s.color_camera.fx, 690.0);
  EXPECT_EQ(s.T_color_depth.translation().norm(), 0.0);
  EXPECT_EQ(s.noise_c0_m, 0.0);
  EXPECT_EQ(s.noise_c2, 0.0);
  EXPECT_EQ(s.noise_z0_m, 0.0) << "the boxes scene's z0";
  EXPECT_EQ(s.quantisation, Quantisation::kNone);
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.threads, 2);
}

TEST(SyntheticSource, PathFramesChoosesHowThePathIsSampled) {
  SourceOptions o;
  o.scene = SceneKind::kCorridor;
  o.frames = 3;
  EXPECT_EQ(sequence_options(o).frames, 3) << "-1: the whole path in `frames` frames";
  o.path_frames = 0;
  EXPECT_EQ(sequence_options(o).frames, -1) << "0: the scene's own sampling";
  o.path_frames = 50;
  EXPECT_EQ(sequence_options(o).frames, 50);
  o.box_mode = BoxMode::kMixed;
  o.box_still_frames = 7;
  EXPECT_TRUE(sequence_options(o).box_mixed);
  EXPECT_EQ(sequence_options(o).box_still_frames, 7);
}

TEST(SyntheticSource, FrameCountIsCappedByThePath) {
  SourceOptions o;
  o.scene = SceneKind::kCorridor;
  EXPECT_EQ(Source(o).frames(), 300);
  o.frames = 12;
  EXPECT_EQ(Source(o).frames(), 12);
  o.path_frames = 5;  // a 5-frame path cannot give 12 frames
  EXPECT_EQ(Source(o).frames(), 5);
}

TEST(SyntheticSource, FrameCarriesExactPoseCamerasStampAndTruth) {
  SourceOptions o;
  o.scene = SceneKind::kBoxes;
  o.frames = 40;
  o.fps = 10;
  o.camera_height_m = 0.5;
  o.width = 320;
  o.height = 180;
  o.color_width = 480;
  o.color_height = 270;
  Source src(o);
  const SourceFrame f = src.render(28);  // box 0 is still (frames 20..49)
  EXPECT_EQ(f.frame.index, 28u);
  EXPECT_DOUBLE_EQ(f.frame.stamp_s, 2.8);
  EXPECT_EQ(f.frame.source, "synthetic:boxes");
  EXPECT_EQ(f.frame.depth.size(), cv::Size(320, 180));
  EXPECT_EQ(f.frame.color.size(), cv::Size(480, 270));
  EXPECT_EQ(f.frame.depth_camera.fx, src.sensor().depth_camera.fx);
  ASSERT_TRUE(f.frame.T_world_camera_gt);
  EXPECT_TRUE(f.frame.T_world_camera_gt->isApprox(src.sequence().T_world_camera(28)));
  EXPECT_TRUE(f.truth.T_world_camera.isApprox(*f.frame.T_world_camera_gt));
  EXPECT_EQ(f.truth.index, 28u);
  ASSERT_EQ(f.truth.boxes.size(), 1u);
  EXPECT_EQ(f.truth.boxes[0].event, "single");
  EXPECT_TRUE(f.truth.boxes[0].stationary);
  EXPECT_TRUE(f.truth.boxes[0].fully_visible);
  EXPECT_EQ(f.truth.platform_plane, Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_STREQ(box_event_name(BoxEvent::kNonBox), "non_box");
}

}  // namespace
