// The box_measure node through the real plugin (rgbdflow::Harness) on a synthetic
// production line (640x360 depth, 960x540 colour, camera 0.3 m above the platform,
// 30 Hz) rendered with rgbdflow_synthetic. With synthetic_rgbd and box_log:
// tests/integration/box.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/render.hpp"

using rgbdflow::BoxMeasurement;
using rgbdflow::BoxStatus;
using rgbdflow::Harness;
namespace rs = rgbdflow::synth;

namespace {

struct Line {
  std::vector<rgbdflow::RgbdFrame> frames;
  std::vector<std::vector<rs::BoxState>> boxes;  ///< truth per frame
};

// One box per cycle: 6 empty + 4 in + `still` still + 4 out frames.
Line render_line(int frames, int still) {
  rs::SequenceOptions so;
  so.kind = rs::SceneKind::kBoxes;
  so.frames = frames;
  so.box_empty_frames = 6;
  so.box_move_frames = 4;
  so.box_still_frames = still;
  const rs::Sequence seq(so);
  rs::SensorOptions sensor = rs::default_sensor(rs::SceneKind::kBoxes);
  sensor.depth_camera = sensor.depth_camera.scaled(640, 360);
  sensor.color_camera = sensor.color_camera.scaled(960, 540);
  rs::Renderer r(sensor);
  const rgbdflow::PinholeCamera &c = sensor.color_camera, &d = sensor.depth_camera;
  Line line;
  for (int i = 0; i < frames; ++i) {
    const auto f = r.render(seq.scene_at(i), seq.T_world_camera(i), i);
    rgbdflow::RgbdFrame fr;
    fr.color = f.color;
    fr.depth = f.depth;
    fr.color_camera = {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
    fr.depth_camera = {d.width, d.height, d.fx, d.fy, d.cx, d.cy};
    fr.T_color_depth = sensor.T_color_depth;
    fr.index = static_cast<std::uint64_t>(i);
    fr.stamp_s = i / 30.0;
    line.frames.push_back(fr);
    line.boxes.push_back(seq.boxes_at(i));
  }
  return line;
}

rgbdflow::Header hdr(std::uint64_t seq) {
  rgbdflow::Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33333333;
  return h;
}

}  // namespace

TEST(BoxMeasureNode, MeasuresAStillBoxOnceInMillimetres) {
  const Line line = render_line(30, 16);
  const double still_time = 0.3;
  Harness h("box_measure", {{"still_time_s", still_time}});
  for (std::size_t i = 0; i < line.frames.size(); ++i) h.push("frame", line.frames[i], hdr(i));
  h.run();
  const auto out = h.outputs<BoxMeasurement>("measurement");
  ASSERT_EQ(out.size(), 1u);
  const BoxMeasurement& m = *out[0];
  ASSERT_EQ(m.status, BoxStatus::kOk) << m.detail;
  EXPECT_EQ(m.status_name, "ok");
  EXPECT_EQ(m.object_index, 0);
  double first_still = -1;
  for (std::size_t i = 0; i < line.boxes.size() && first_still < 0; ++i)
    if (!line.boxes[i].empty() && line.boxes[i][0].stationary) first_still = line.frames[i].stamp_s;
  ASSERT_GE(first_still, 0);
  EXPECT_GE(m.stamp_s, first_still + still_time - 1e-6);
  EXPECT_LE(m.stamp_s, first_still + still_time + 0.07);
  const auto seq = static_cast<std::size_t>(m.seq);
  ASSERT_LT(seq, line.boxes.size());
  ASSERT_FALSE(line.boxes[seq].empty());
  const Eigen::Vector3d truth_mm = line.boxes[seq][0].size_m * 1e3;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.dims_mm[i], truth_mm[i], 1.0) << "dim " << i;
    EXPECT_NEAR(m.depth_only_dims_mm[i], truth_mm[i], 2.0) << "dim " << i;
    EXPECT_GT(m.sigma_mm[i], 0.0);
  }
  EXPECT_TRUE(m.colour_refined);
  EXPECT_GE(m.frames_averaged, 9);
  EXPECT_TRUE(h.warnings().empty());
}

TEST(BoxMeasureNode, DepthOnlyWhenColourRefinementIsOff) {
  const Line line = render_line(30, 16);
  Harness h("box_measure", {{"still_time_s", 0.3}, {"refine_colour", false}});
  for (std::size_t i = 0; i < line.frames.size(); ++i) h.push("frame", line.frames[i], hdr(i));
  h.run();
  const auto out = h.outputs<BoxMeasurement>("measurement");
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0]->status, BoxStatus::kOk) << out[0]->detail;
  EXPECT_FALSE(out[0]->colour_refined);
  EXPECT_EQ(out[0]->dims_mm, out[0]->depth_only_dims_mm);
}

TEST(BoxMeasureNode, NoDepthIsANoPlatformEventWithAWarning) {
  Line line = render_line(6, 16);
  for (auto& f : line.frames) f.depth = cv::Mat(f.depth.size(), CV_32F, cv::Scalar(0));
  Harness h("box_measure", {{"background_frames", std::int64_t{3}}});
  for (std::size_t i = 0; i < line.frames.size(); ++i) h.push("frame", line.frames[i], hdr(i));
  h.run();
  const auto out = h.outputs<BoxMeasurement>("measurement");
  ASSERT_EQ(out.size(), 2u);  // twice 3 learning frames, both without a platform
  for (const auto& m : out) {
    EXPECT_EQ(m->status, BoxStatus::kNoPlatform);
    EXPECT_EQ(m->status_name, "no_platform");
    EXPECT_EQ(m->dims_mm, Eigen::Vector3d::Zero());
  }
  ASSERT_EQ(h.warnings().size(), 2u);
  EXPECT_NE(h.warnings()[0].find("no_platform"), std::string::npos) << h.warnings()[0];
}
