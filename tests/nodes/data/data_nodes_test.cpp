// The data nodes through their real plugins (rgbdflow::Harness): tum_rgbd, gt_pose
// and the four sinks.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "data_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::test::TempDir;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(TumRgbdNode, EmitsFramesWithSeqStampAndGroundTruth) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  Harness h("tum_rgbd", {{"path", tmp.path()}});
  EXPECT_TRUE(h.spec().is_source());
  h.run();
  EXPECT_TRUE(h.finished());
  const auto& packets = h.packets("frame");
  ASSERT_EQ(packets.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(packets[i].header().seq, i);
    EXPECT_EQ(packets[i].header().stamp_ns, static_cast<std::int64_t>(std::llround((1.0 + 0.1 * i) * 1e9)));
    const auto f = packets[i].as<rgbdflow::RgbdFrame>();
    ASSERT_TRUE(f);
    EXPECT_NEAR(f->depth.at<float>(3, 3), 1.0 + 0.1 * i, 1e-6);
    EXPECT_TRUE(f->T_world_camera_gt);
  }
  EXPECT_TRUE(h.warnings().empty());
}

TEST(TumRgbdNode, OnErrorSkipCountsWarningsStopThrowsNamingTheFile) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  rgbdflow::test::write_text(tmp.file("rgb/000002.png"), "not a png");
  {
    Harness h("tum_rgbd", {{"path", tmp.path()}, {"on_error", std::string("skip")}});
    h.run();
    ASSERT_EQ(h.packets("frame").size(), 4u);
    EXPECT_EQ(h.packets("frame")[2].header().seq, 3u);  // seq stays the frame index
    ASSERT_EQ(h.warnings().size(), 1u);
    EXPECT_HAS(h.warnings()[0], "rgb/000002.png");
    EXPECT_HAS(h.warnings()[0], "rgb.txt:5");
  }
  Harness h("tum_rgbd", {{"path", tmp.path()}, {"on_error", std::string("stop")}});
  try {
    h.run();
    FAIL() << "expected a DataError";
  } catch (const std::exception& e) {
    EXPECT_HAS(e.what(), "rgb/000002.png");
  }
  EXPECT_EQ(h.packets("frame").size(), 2u);  // frames before the bad one were emitted
}

TEST(TumRgbdNode, MissingDirectoryFailsAtConstruction) {
  try {
    Harness h("tum_rgbd", {{"path", std::string("/nonexistent/tum")}});
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_HAS(e.what(), "/nonexistent/tum");
  }
}

TEST(TumRgbdNode, StartAndMaxFrames) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  Harness h("tum_rgbd", {{"path", tmp.path()}, {"start", std::int64_t{1}}, {"max_frames", std::int64_t{2}}});
  h.run();
  ASSERT_EQ(h.packets("frame").size(), 2u);
  EXPECT_EQ(h.packets("frame")[0].header().seq, 1u);
}

TEST(GtPoseNode, GroundTruthOrInvalid) {
  Harness h("gt_pose");
  rgbdflow::RgbdFrame f;
  f.stamp_s = 3.5;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  f.T_world_camera_gt = T;
  rgbdflow::Header hd;
  hd.seq = 0;
  h.push("frame", f, hd);
  f.T_world_camera_gt.reset();
  hd.seq = 1;
  h.push("frame", f, hd);
  h.run();
  const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[0]->valid);
  EXPECT_EQ(poses[0]->T_world_camera.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(poses[0]->stamp_s, 3.5);
  EXPECT_FALSE(poses[1]->valid);
}

TEST(TrajectoryWriterNode, WritesValidPosesInFlushAndCountsInvalid) {
  TempDir tmp;
  Harness h("trajectory_writer", {{"file", std::string("sub/traj.txt")}}, tmp.path());
  for (int i = 0; i < 6; ++i) {
    rgbdflow::PoseStamped p;
    p.stamp_s = 10 + 0.5 * i;
    p.T_world_camera.translation() = Eigen::Vector3d(i, 0, 0);
    p.valid = i != 3;
    rgbdflow::Header hd;
    hd.seq = static_cast<std::uint64_t>(i);
    h.push("pose", p, hd);
  }
  h.run(SIZE_MAX, false);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("sub/traj.txt")));  // nothing before flush
  h.run();                                                          // flushes
  const auto r = rgbdflow::io::read_tum_trajectory(tmp.file("sub/traj.txt"));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.poses.size(), 5u);
  EXPECT_DOUBLE_EQ(r.poses[3].stamp_s, 12.0);  // pose 3 (invalid) left out
  EXPECT_EQ(r.poses[3].T_world_camera.translation().x(), 4);
  ASSERT_EQ(h.warnings().size(), 1u);
  EXPECT_HAS(h.warnings()[0], "1 invalid pose");
}

TEST(PlyWriterNode, AccumulatesCloudsAndWritesMesh) {
  TempDir tmp;
  Harness h("ply_writer", {{"file", std::string("all.ply")}, {"accumulate", true}}, tmp.path());
  for (int k = 0; k < 3; ++k) {
    rgbdflow::PointCloud c;
    for (int i = 0; i < 10; ++i) c.points.emplace_back(k, i, 0);
    if (k == 1) c.colors.assign(10, {255, 0, 0});
    rgbdflow::Header hd;
    hd.seq = static_cast<std::uint64_t>(k);
    h.push("cloud", c, hd);
  }
  h.run();
  const auto r = rgbdflow::io::read_ply(tmp.file("all.ply"));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.cloud.points.size(), 30u);
  ASSERT_EQ(r.cloud.colors.size(), 30u);
  EXPECT_EQ(r.cloud.colors[0][0], 128);  // filled
  EXPECT_EQ(r.cloud.colors[10][0], 255);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("mesh.ply")));

  Harness m("ply_writer", {{"file", std::string("last.ply")}}, tmp.path());
  rgbdflow::TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  m.push("mesh", mesh);
  m.run();
  const auto rm = rgbdflow::io::read_ply(tmp.file("mesh.ply"));
  ASSERT_TRUE(rm.ok) << rm.error;
  EXPECT_EQ(rm.mesh.triangles.size(), 1u);
}

TEST(ImageWriterNode, PatternWithSeqAndName) {
  TempDir tmp;
  Harness h("image_writer", {{"pattern", std::string("img/{name}_%04d.png")}}, tmp.path());
  rgbdflow::Image a{cv::Mat(4, 5, CV_8UC3, cv::Scalar(1, 2, 3)), "color"};
  rgbdflow::Image d{cv::Mat(4, 5, CV_32FC1, cv::Scalar(1.5)), "depth"};
  rgbdflow::Header hd;
  hd.seq = 7;
  h.push("image", a, hd);
  hd.seq = 8;
  h.push("image", d, hd);
  h.run();
  const cv::Mat c = cv::imread(tmp.file("img/color_0007.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  const cv::Mat z = cv::imread(tmp.file("img/depth_0008.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(z.type(), CV_16UC1);
  EXPECT_EQ(z.at<std::uint16_t>(0, 0), 1500);
  EXPECT_THROW(Harness("image_writer", {{"pattern", std::string("img.png")}}), std::exception);
  EXPECT_THROW(Harness("image_writer", {{"pattern", std::string("%s_%d.png")}}), std::exception);
}

TEST(ReportWriterNode, LastReportOfEachNameWins) {
  TempDir tmp;
  Harness h("report_writer", {{"dir", std::string("reports")}}, tmp.path());
  h.push("report", rgbdflow::Report{"reg", "{\"n\": 1}", "# one"}, rgbdflow::Header{0, 0, ""});
  h.push("report", rgbdflow::Report{"reg", "{\"n\": 2}", "# two"}, rgbdflow::Header{1, 0, ""});
  h.push("report", rgbdflow::Report{"other", "{}", "x"}, rgbdflow::Header{2, 0, ""});
  h.run();
  EXPECT_EQ(read_all(tmp.file("reports/reg.json")), "{\"n\": 2}\n");
  EXPECT_EQ(read_all(tmp.file("reports/reg.md")), "# two\n");
  EXPECT_TRUE(std::filesystem::exists(tmp.file("reports/other.md")));
}

TEST(TumRgbdNode, Kitchen50ThroughThePlugin) {
  const std::string dir = rgbdflow::test::kitchen50();
  if (dir.empty()) GTEST_SKIP() << "kitchen-50 not found";
  Harness h("tum_rgbd", {{"path", dir}});
  h.run();
  const auto frames = h.outputs<rgbdflow::RgbdFrame>("frame");
  ASSERT_EQ(frames.size(), 50u);
  for (const auto& f : frames) ASSERT_TRUE(f->T_world_camera_gt);
  EXPECT_DOUBLE_EQ(frames[0]->depth_camera.fx, 585.0);
}

}  // namespace
