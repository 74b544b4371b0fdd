// TUM RGB-D directory reader: a tiny dataset written by the test (association,
// depth conversion, ground-truth interpolation), every bad-input case with the file
// and line in the message, and kitchen-50 when present.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/io/tum_dataset.hpp"

namespace {

using rgbdflow::io::TumOptions;
using rgbdflow::io::TumReader;
using rgbdflow::test::TempDir;
using rgbdflow::test::write_text;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

TEST(TumReader, ReadsTinyDataset) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  TumReader reader;
  const auto open = reader.open(tmp.path(), TumOptions{});
  ASSERT_TRUE(open.ok) << open.error;
  ASSERT_EQ(reader.size(), 5u);
  EXPECT_DOUBLE_EQ(reader.depth_scale(), 1000.0);  // from camera.yaml
  for (std::size_t i = 0; i < 5; ++i) {
    auto r = reader.load(i);
    ASSERT_TRUE(r.ok) << r.error;
    const auto& f = r.frame;
    EXPECT_EQ(f.color.type(), CV_8UC3);
    EXPECT_EQ(f.depth.type(), CV_32FC1);
    EXPECT_NEAR(f.stamp_s, 1.0 + 0.1 * i, 1e-9);
    EXPECT_NEAR(f.depth.at<float>(2, 3), 1.0 + 0.1 * i, 1e-6);
    EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);  // raw 0: missing
    EXPECT_EQ(f.depth.at<float>(0, 1), 0.0f);  // raw 65535: missing
    EXPECT_EQ(f.color.at<cv::Vec3b>(1, 1)[0], 10 * i);
    EXPECT_DOUBLE_EQ(f.color_camera.fx, 10.0);
    ASSERT_TRUE(f.T_world_camera_gt);
    // Ground truth at 5 Hz: x = t - 1, yaw = 0.5 (t - 1), interpolated (slerp) at odd frames.
    const double t = f.stamp_s - 1.0;
    EXPECT_NEAR(f.T_world_camera_gt->translation().x(), t, 1e-6);
    EXPECT_NEAR(Eigen::AngleAxisd(f.T_world_camera_gt->rotation()).angle(), 0.5 * t, 1e-6);
  }
  // depth_max_m: 1.25 m cuts frames 3 and 4 (1.3 m, 1.4 m) to no depth.
  TumOptions o;
  o.depth_max_m = 1.25;
  ASSERT_TRUE(reader.open(tmp.path(), o).ok);
  EXPECT_EQ(reader.load(2).frame.depth.at<float>(2, 3), 1.2f);
  EXPECT_EQ(reader.load(3).frame.depth.at<float>(2, 3), 0.0f);
  // Explicit depth scale wins over camera.yaml.
  o.depth_scale = 5000;
  ASSERT_TRUE(reader.open(tmp.path(), o).ok);
  EXPECT_NEAR(reader.load(0).frame.depth.at<float>(2, 3), 0.2, 1e-6);
}

TEST(TumReader, AssociationToleranceAndPresets) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  std::filesystem::remove(tmp.file("camera.yaml"));
  TumReader reader;
  auto r = reader.open(tmp.path(), TumOptions{});
  EXPECT_FALSE(r.ok);
  EXPECT_HAS(r.error, "no intrinsics");
  TumOptions o;
  o.preset = "fr2";
  o.tolerance_s = 0.003;  // depth is 4 ms after colour: nothing associates
  r = reader.open(tmp.path(), o);
  EXPECT_FALSE(r.ok);
  EXPECT_HAS(r.error, "no colour/depth pair");
  o.tolerance_s = 0.02;
  ASSERT_TRUE(reader.open(tmp.path(), o).ok);
  EXPECT_DOUBLE_EQ(reader.depth_scale(), 5000.0);  // TUM default without camera.yaml
  EXPECT_DOUBLE_EQ(reader.calibration().color.fx, 520.9);
  const auto f = reader.load(0);
  EXPECT_FALSE(f.ok);  // 8x6 images against 640x480 intrinsics
  EXPECT_HAS(f.error, "rgb/000000.png");
  EXPECT_HAS(f.error, "intrinsics say 640x480");
}

struct BadCase {
  const char* name;
  void (*corrupt)(const std::string& dir);
  std::vector<std::string> expect;  ///< parts of the message: file, list file:line, reason
  bool at_open;                     ///< fails in open() rather than load()
};

class TumBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(TumBadInput, ClearErrorNamingFileAndLine) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  GetParam().corrupt(tmp.path());
  TumReader reader;
  const auto open = reader.open(tmp.path(), TumOptions{});
  std::string error = open.error;
  if (!GetParam().at_open) {
    ASSERT_TRUE(open.ok) << open.error;
    for (std::size_t i = 0; i < reader.size() && error.empty(); ++i) {
      const auto r = reader.load(i);
      if (!r.ok) error = r.error;
    }
  } else {
    EXPECT_FALSE(open.ok);
  }
  ASSERT_FALSE(error.empty());
  for (const auto& part : GetParam().expect) EXPECT_HAS(error, part);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, TumBadInput,
    ::testing::Values(
        BadCase{"missing_list",
                [](const std::string& d) { std::filesystem::remove(d + "/depth.txt"); },
                {"depth.txt", "no such file"},
                true},
        BadCase{"missing_image",
                [](const std::string& d) { std::filesystem::remove(d + "/rgb/000002.png"); },
                {"rgb/000002.png", "rgb.txt:5", "frame 2", "no such file"},
                false},
        BadCase{"corrupt_png",
                [](const std::string& d) { write_text(d + "/depth/000003.png", "\x89PNG\r\n garbage"); },
                {"depth/000003.png", "depth.txt:5", "cannot read or decode"},
                false},
        BadCase{"depth_8bit",
                [](const std::string& d) { cv::imwrite(d + "/depth/000001.png", cv::Mat(6, 8, CV_8UC1, 7)); },
                {"depth/000001.png", "depth.txt:3", "16-bit"},
                false},
        BadCase{"size_mismatch",
                [](const std::string& d) { cv::imwrite(d + "/rgb/000004.png", cv::Mat(6, 10, CV_8UC3)); },
                {"rgb/000004.png", "rgb.txt:7", "10x6"},
                false},
        BadCase{"unsorted",
                [](const std::string& d) {
                  write_text(d + "/depth.txt",
                             "1.0 depth/000000.png\n1.2 depth/000001.png\n1.1 depth/000002.png\n");
                },
                {"depth.txt:3", "not strictly increasing"},
                true},
        BadCase{"malformed_list",
                [](const std::string& d) { write_text(d + "/rgb.txt", "# c\n1.0 rgb/000000.png\n1.1\n"); },
                {"rgb.txt:3", "expected 'timestamp filename'"},
                true},
        BadCase{"malformed_gt",
                [](const std::string& d) {
                  write_text(d + "/groundtruth.txt", "1.0 0 0 0 0 0 0 1\n1.2 0 0 0 0 0\n");
                },
                {"groundtruth.txt:2", "expected 8 numbers"},
                true},
        BadCase{"bad_camera_yaml",
                [](const std::string& d) { write_text(d + "/camera.yaml", "width: 8\nheight: six\n"); },
                {"camera.yaml:2", "'height' must be a number"},
                true},
        BadCase{"not_a_directory",
                [](const std::string& d) { std::filesystem::remove_all(d); },
                {"not a directory"},
                true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(TumReader, SkipMalformedLinesWithWarnings) {
  TempDir tmp;
  rgbdflow::test::write_tiny_tum(tmp.path());
  write_text(tmp.file("rgb.txt"), "1.0 rgb/000000.png\nbroken line here\n1.1 rgb/000001.png\n");
  TumOptions o;
  o.skip_malformed = true;
  TumReader reader;
  const auto r = reader.open(tmp.path(), o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(reader.size(), 2u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_HAS(r.warnings[0], "rgb.txt:2");
}

TEST(TumReader, Kitchen50) {
  const std::string dir = rgbdflow::test::kitchen50();
  if (dir.empty()) GTEST_SKIP() << "kitchen-50 not found (set RGBDFLOW_TEST_DATA)";
  TumReader reader;
  const auto open = reader.open(dir, TumOptions{});
  ASSERT_TRUE(open.ok) << open.error;
  ASSERT_EQ(reader.size(), 50u);
  EXPECT_DOUBLE_EQ(reader.depth_scale(), 1000.0);
  EXPECT_DOUBLE_EQ(reader.calibration().depth.fx, 585.0);
  ASSERT_EQ(reader.ground_truth().size(), 50u);
  for (std::size_t i : {std::size_t{0}, std::size_t{25}, std::size_t{49}}) {
    const auto r = reader.load(i);
    ASSERT_TRUE(r.ok) << r.error;
    const cv::Mat& d = r.frame.depth;
    EXPECT_EQ(d.size(), cv::Size(640, 480));
    cv::Mat valid = d > 0;
    const double share = cv::countNonZero(valid) / static_cast<double>(d.total());
    EXPECT_GT(share, 0.5) << i;
    double mn, mx;
    cv::minMaxLoc(d, &mn, &mx, nullptr, nullptr, valid);
    EXPECT_GT(mn, 0.2);   // Kinect v1 minimum range ~0.4 m
    EXPECT_LT(mx, 10.0);  // 65535 raw values are gone
    EXPECT_GT(cv::mean(d, valid)[0], 0.5);
    EXPECT_LT(cv::mean(d, valid)[0], 4.0);
    ASSERT_TRUE(r.frame.T_world_camera_gt);
    // Frame times equal gt times: the pose is the file's, exactly.
    const auto& gt = reader.ground_truth()[i];
    EXPECT_NEAR(gt.stamp_s, r.frame.stamp_s, 1e-9);
    EXPECT_LT((gt.T_world_camera.matrix() - r.frame.T_world_camera_gt->matrix()).norm(), 1e-9);
  }
}

}  // namespace
