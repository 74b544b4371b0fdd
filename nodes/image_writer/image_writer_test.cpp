// image_writer through its real plugin (rgbdflow::Harness).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "io_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::test::TempDir;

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

TEST(ImageWriterNode, FrameGivesItsColourAndDepth) {
  TempDir tmp;
  Harness h("image_writer", {{"pattern", std::string("{name}/%06d.png")}}, tmp.path());
  rgbdflow::RgbdFrame f;
  f.color = cv::Mat(4, 5, CV_8UC3, cv::Scalar(9, 8, 7));
  f.depth = cv::Mat(4, 5, CV_32FC1, cv::Scalar(0.25));
  rgbdflow::Header hd;
  hd.seq = 3;
  h.push("frame", f, hd);
  h.run();
  const cv::Mat c = cv::imread(tmp.file("color/000003.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.at<cv::Vec3b>(1, 1), cv::Vec3b(9, 8, 7));
  const cv::Mat z = cv::imread(tmp.file("depth/000003.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(z.type(), CV_16UC1);
  EXPECT_EQ(z.at<std::uint16_t>(1, 1), 250);
}

TEST(ImageWriterNode, AnEmptyImageIsADataErrorNamingSeqAndFile) {
  TempDir tmp;
  Harness h("image_writer", {}, tmp.path());
  rgbdflow::Header hd;
  hd.seq = 5;
  h.push("image", rgbdflow::Image{cv::Mat(), "x"}, hd);
  try {
    h.run();
    FAIL() << "expected a DataError";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("image 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("img_000005.png"), std::string::npos) << e.what();
  }
}

}  // namespace
