// Algorithm tests of box dimensioning on short synthetic production-line sequences
// (640x360 depth, 960x540 colour, camera 0.3 m above the platform): a known box is
// measured within tolerance, and each bad input gets its status and no dimensions.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/box/box_measure.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rs = rgbdflow::synth;
namespace bx = rgbdflow::box;

namespace {

rgbdflow::PinholeCamera cam(const rgbdflow::PinholeCamera& c) {
  return {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
}

struct Line {
  rs::SequenceOptions so;
  rs::SensorOptions sensor;
  std::unique_ptr<rs::Sequence> seq;
  std::unique_ptr<rs::Renderer> r;
  explicit Line(bool mixed, double height_m = 0.3) {
    so.kind = rs::SceneKind::kBoxes;
    so.camera_height_m = height_m;
    so.box_mixed = mixed;
    so.frames = 400;
    seq = std::make_unique<rs::Sequence>(so);
    sensor = rs::default_sensor(rs::SceneKind::kBoxes);
    sensor.depth_camera = sensor.depth_camera.scaled(640, 360);
    sensor.color_camera = sensor.color_camera.scaled(960, 540);
    r = std::make_unique<rs::Renderer>(sensor);
  }
  rs::RenderedFrame frame(int i) { return r->render(seq->scene_at(i), seq->T_world_camera(i), i); }
  /// First still frame of cycle c.
  int still(int c) const { return c * seq->box_cycle_frames() + so.box_empty_frames + so.box_move_frames; }
  bx::PlaneFit platform(const bx::Options& o) {
    return bx::fit_platform(frame(0).depth, cam(sensor.depth_camera), o);
  }
  bx::Measurement measure(int c, const bx::Options& o) {
    const auto f = frame(still(c));
    return bx::measure_box(f.depth, f.color, cam(sensor.depth_camera), cam(sensor.color_camera),
                           sensor.T_color_depth, platform(o), o);
  }
};

}  // namespace

TEST(BoxAlgo, LearnsThePlatformPlane) {
  Line line(false);
  const bx::PlaneFit p = line.platform(bx::Options{});
  ASSERT_TRUE(p.ok);
  EXPECT_GT(p.inlier_share, 0.9);
  EXPECT_NEAR(p.d, 0.3, 0.001);  // camera 0.3 m above the platform
  EXPECT_NEAR(std::abs(p.n.z()), 1.0, 1e-3);
}

TEST(BoxAlgo, NoPlatformInAnEmptyDepthImage) {
  Line line(false);
  const cv::Mat none(360, 640, CV_32F, cv::Scalar(0));
  EXPECT_FALSE(bx::fit_platform(none, cam(line.sensor.depth_camera), bx::Options{}).ok);
}

TEST(BoxAlgo, MeasuresAKnownBoxWithinTolerance) {
  Line line(false);
  bx::Options o;
  for (int c : {0, 1}) {
    const auto truth = line.seq->boxes_at(line.still(c)).at(0).size_m;
    const bx::Measurement m = line.measure(c, o);
    ASSERT_EQ(m.status, bx::Status::kOk) << m.detail;
    EXPECT_TRUE(m.colour_refined) << m.detail;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(m.depth_dims_m[i], truth[i], 0.002) << "depth-only dim " << i;
      EXPECT_NEAR(m.dims_m[i], truth[i], 0.001) << "colour-refined dim " << i;
      EXPECT_GT(m.sigma_m[i], 0.0);
      EXPECT_LT(m.sigma_m[i], 0.002);
    }
    EXPECT_GE(m.dims_m.x(), m.dims_m.y());
  }
}

TEST(BoxAlgo, DepthOnlyWhenColourIsMissing) {
  Line line(false);
  bx::Options o;
  const auto f = line.frame(line.still(0));
  const bx::Measurement m =
      bx::measure_box(f.depth, cv::Mat(), cam(line.sensor.depth_camera), cam(line.sensor.color_camera),
                      line.sensor.T_color_depth, line.platform(o), o);
  ASSERT_EQ(m.status, bx::Status::kOk);
  EXPECT_FALSE(m.colour_refined);
  EXPECT_EQ(m.dims_m, m.depth_dims_m);
}

TEST(BoxAlgo, EachBadInputGetsItsStatusAndNoDimensions) {
  Line line(true);  // cycles: single, pair, single, border, single, non-box
  bx::Options o;
  const std::pair<int, bx::Status> cases[] = {
      {1, bx::Status::kMultipleObjects}, {3, bx::Status::kTouchingBorder}, {5, bx::Status::kNotABox}};
  for (const auto& [cycle, status] : cases) {
    const bx::Measurement m = line.measure(cycle, o);
    EXPECT_EQ(m.status, status) << "cycle " << cycle << ": " << bx::status_name(m.status) << " " << m.detail;
    EXPECT_EQ(m.dims_m, Eigen::Vector3d::Zero());
    EXPECT_EQ(m.depth_dims_m, Eigen::Vector3d::Zero());
  }
  EXPECT_EQ(line.measure(2, o).status, bx::Status::kOk);
}

TEST(BoxAlgo, StateMachineReportsNoPlatform) {
  Line line(false);
  bx::Options o;
  o.background_frames = 2;
  bx::BoxMeasurer bm(o);
  bx::BoxMeasurer::Frame f;
  f.depth = cv::Mat(360, 640, CV_32F, cv::Scalar(0));
  f.depth_cam = cam(line.sensor.depth_camera);
  f.color_cam = cam(line.sensor.color_camera);
  EXPECT_FALSE(bm.step(f).has_value());
  f.seq = 1;
  const auto ev = bm.step(f);
  ASSERT_TRUE(ev.has_value());
  EXPECT_EQ(ev->status, bx::Status::kNoPlatform);
  EXPECT_EQ(bm.state(), bx::Status::kLearning);  // learns again from the next frames
}

TEST(BoxAlgo, EventsBecomeBoxMeasurementsInMillimetres) {
  bx::Measurement m;
  m.status = bx::Status::kOk;
  m.object_index = 2;
  m.seq = 40;
  m.stamp_s = 1.25;
  m.dims_m = Eigen::Vector3d(0.2, 0.1, 0.05);
  m.sigma_m = Eigen::Vector3d(1e-4, 2e-4, 3e-4);
  m.depth_dims_m = Eigen::Vector3d(0.201, 0.101, 0.05);
  m.colour_refined = true;
  m.frames_averaged = 12;
  m.top_rms_m = 0.0004;
  const rgbdflow::BoxMeasurement ok = bx::to_box_measurement(m);
  EXPECT_TRUE(ok.valid());
  EXPECT_EQ(ok.status_name, "ok");
  EXPECT_EQ(ok.object_index, 2);
  EXPECT_EQ(ok.seq, 40u);
  EXPECT_EQ(ok.frames_averaged, 12);
  EXPECT_TRUE((ok.dims_mm - Eigen::Vector3d(200, 100, 50)).norm() < 1e-9);
  EXPECT_TRUE((ok.sigma_mm - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() < 1e-9);
  EXPECT_NEAR(ok.depth_only_dims_mm.x(), 201, 1e-9);
  EXPECT_NEAR(ok.top_rms_mm, 0.4, 1e-12);
  EXPECT_TRUE(ok.colour_refined);
  // Any other status: no number that could be mistaken for a measurement.
  m.status = bx::Status::kNotABox;
  m.detail = "fill 0.62";
  const rgbdflow::BoxMeasurement bad = bx::to_box_measurement(m);
  EXPECT_FALSE(bad.valid());
  EXPECT_EQ(bad.status, rgbdflow::BoxStatus::kNotABox);
  EXPECT_EQ(bad.status_name, "not_a_box");
  EXPECT_EQ(bad.detail, "fill 0.62");
  EXPECT_EQ(bad.dims_mm, Eigen::Vector3d::Zero());
  EXPECT_EQ(bad.depth_only_dims_mm, Eigen::Vector3d::Zero());
  EXPECT_FALSE(bad.colour_refined);
  const std::pair<bx::Status, rgbdflow::BoxStatus> events[] = {
      {bx::Status::kOk, rgbdflow::BoxStatus::kOk},
      {bx::Status::kNoPlatform, rgbdflow::BoxStatus::kNoPlatform},
      {bx::Status::kTouchingBorder, rgbdflow::BoxStatus::kTouchingBorder},
      {bx::Status::kMultipleObjects, rgbdflow::BoxStatus::kMultipleObjects},
      {bx::Status::kNotABox, rgbdflow::BoxStatus::kNotABox},
      {bx::Status::kNotStationary, rgbdflow::BoxStatus::kNotStationary}};
  for (const auto& [s, b] : events) EXPECT_EQ(bx::box_status(s), b) << bx::status_name(s);
}

TEST(BoxAlgo, StepOnAnRgbdFrameIsStepOnItsParts) {
  Line line(false);
  bx::Options o;
  o.background_frames = 2;
  bx::BoxMeasurer a(o), b(o);
  for (int i = 0; i < 2; ++i) {
    const auto f = line.frame(i);
    rgbdflow::RgbdFrame fr;
    fr.depth = f.depth;
    fr.color = f.color;
    fr.depth_camera = cam(line.sensor.depth_camera);
    fr.color_camera = cam(line.sensor.color_camera);
    fr.T_color_depth = line.sensor.T_color_depth;
    fr.stamp_s = i / 30.0;
    bx::BoxMeasurer::Frame parts{f.depth,         f.color,          fr.depth_camera,
                                 fr.color_camera, fr.T_color_depth, static_cast<std::uint64_t>(i),
                                 fr.stamp_s};
    EXPECT_EQ(a.step(fr, static_cast<std::uint64_t>(i)).has_value(), b.step(parts).has_value());
  }
  EXPECT_EQ(a.state(), bx::Status::kEmpty);
  EXPECT_EQ(b.state(), bx::Status::kEmpty);
  EXPECT_EQ(a.platform().d, b.platform().d);
  EXPECT_EQ(a.platform().n, b.platform().n);
}
