// tum_rgbd through its real plugin (rgbdflow::Harness): a tiny TUM folder, bad frames, kitchen-50.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::test::TempDir;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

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
