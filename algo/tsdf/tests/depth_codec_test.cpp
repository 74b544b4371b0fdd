// Algorithm tests of the lossless depth codecs (depth_codec.hpp: row differences +
// zstd, JPEG-LS through CharLS), each test for both:
// bit-exact round trips on images with known content (smooth surfaces, steps, holes,
// every 16-bit value, large residuals) and on real Kinect depth (kitchen-50, skipped when absent);
// cut-short and mistyped input refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/tsdf/depth_codec.hpp"

namespace rgbdflow::vdb {
namespace {

class DepthCodecTest : public ::testing::TestWithParam<DepthCodec> {};

void expect_round_trip(const cv::Mat& d16, const std::string& what, DepthCodec codec) {
  const std::vector<std::uint8_t> bytes = encode_depth16(d16, codec);
  const cv::Mat back = decode_depth16(bytes, d16.size(), codec);
  ASSERT_EQ(back.type(), CV_16UC1) << what;
  ASSERT_EQ(back.size(), d16.size()) << what;
  EXPECT_EQ(cv::norm(back, d16, cv::NORM_INF), 0.0) << what;
}

/// A tilted plane 1-3 m away in 0.2 mm units, a box in front of it, a hole, sensor noise.
cv::Mat scene(int w, int h, double noise_units, std::uint32_t seed) {
  cv::Mat d(h, w, CV_16UC1);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_units);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      double z = 5000.0 * (1.0 + 2.0 * u / w + 0.3 * v / h);
      if (u > w / 3 && u < w / 2 && v > h / 4 && v < h / 2) z = 4000.0;  // a box
      z += n(rng);
      if (u > 2 * w / 3 && v > 2 * h / 3) z = 0;  // missing depth
      d.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::clamp(z, 0.0, 65535.0));
    }
  return d;
}

TEST_P(DepthCodecTest, SmoothSurfacesStepsAndHolesComeBackBitForBitAndSmallerThanRaw) {
  for (const double noise : {0.0, 3.0, 30.0}) {
    const cv::Mat d = scene(640, 480, noise, 7);
    expect_round_trip(d, "noise " + std::to_string(noise), GetParam());
    const std::size_t raw = d.total() * d.elemSize();
    // A noise-free plane needs a few bits per pixel, noise of 3 units (0.6 mm) under 8.
    if (noise <= 3.0) {
      EXPECT_LT(encode_depth16(d, GetParam()).size(), raw / 2) << noise;
    }
  }
}

TEST_P(DepthCodecTest, EveryValueAndTheLargestResidualsRoundTrip) {
  // Alternating 0 / 65535 (residuals of +-65535: escapes), a ramp over all 65536 values,
  // uniform noise, and sizes of one pixel, one row and one column.
  cv::Mat alt(37, 53, CV_16UC1);
  for (int v = 0; v < alt.rows; ++v)
    for (int u = 0; u < alt.cols; ++u) alt.at<std::uint16_t>(v, u) = ((u + v) % 2) ? 65535 : 0;
  expect_round_trip(alt, "alternating extremes", GetParam());
  cv::Mat ramp(256, 256, CV_16UC1);
  for (int i = 0; i < 65536; ++i) ramp.at<std::uint16_t>(i / 256, i % 256) = static_cast<std::uint16_t>(i);
  expect_round_trip(ramp, "every value", GetParam());
  cv::Mat noise(100, 120, CV_16UC1);
  cv::randu(noise, cv::Scalar(0), cv::Scalar(65536));
  expect_round_trip(noise, "uniform noise", GetParam());
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(77, 1), cv::Size(1, 77)}) {
    cv::Mat m(s, CV_16UC1);
    cv::randu(m, cv::Scalar(0), cv::Scalar(65536));
    expect_round_trip(m, std::to_string(s.width) + "x" + std::to_string(s.height), GetParam());
  }
  expect_round_trip(cv::Mat::zeros(480, 640, CV_16UC1), "all missing", GetParam());
}

TEST_P(DepthCodecTest, RunsOfEqualDepthRoundTripAndCostLittle) {
  // Flat and missing areas (run mode): runs ending at the row's end, runs of one pixel,
  // runs broken by a single different pixel, a whole image of one value.
  cv::Mat d(120, 160, CV_16UC1, cv::Scalar(12345));
  for (int v = 0; v < d.rows; ++v) {
    d.at<std::uint16_t>(v, (7 * v) % d.cols) = static_cast<std::uint16_t>(12345 + v);
    if (v % 3 == 0) d.at<std::uint16_t>(v, d.cols - 1) = 0;
  }
  d(cv::Rect(40, 30, 50, 40)).setTo(0);
  expect_round_trip(d, "flat with breaks", GetParam());
  EXPECT_LT(encode_depth16(d, GetParam()).size(), d.total() / 8) << "under one bit per pixel";
  const cv::Mat one(480, 640, CV_16UC1, cv::Scalar(4321));
  expect_round_trip(one, "one value", GetParam());
  EXPECT_LT(encode_depth16(one, GetParam()).size(), 480u * 8) << "a few bytes per row";
}

TEST_P(DepthCodecTest, RealKinectDepthRoundTrips) {
  const char* env = std::getenv("RGBDFLOW_TEST_DATA");
  const std::string dir = std::string(env ? env : "/work/shared/data") + "/kitchen-50/depth";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " not found";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (n == 5) break;
    const cv::Mat d = cv::imread(e.path().string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(d.type(), CV_16UC1) << e.path();
    expect_round_trip(d, e.path().string(), GetParam());
    EXPECT_LT(encode_depth16(d, GetParam()).size(), d.total() * d.elemSize() / 2) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 5);
}

TEST_P(DepthCodecTest, CutShortOrMistypedInputIsRefused) {
  const cv::Mat d = scene(64, 48, 3.0, 1);
  std::vector<std::uint8_t> bytes = encode_depth16(d, GetParam());
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(decode_depth16(bytes, d.size(), GetParam()), std::runtime_error);
  EXPECT_THROW(decode_depth16({}, d.size(), GetParam()), std::runtime_error);
  EXPECT_THROW(encode_depth16(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0f)), GetParam()), std::invalid_argument);
}

TEST_P(DepthCodecTest, AnImageOfAnotherSizeIsRefused) {
  const cv::Mat d = scene(64, 48, 3.0, 2);
  const std::vector<std::uint8_t> bytes = encode_depth16(d, GetParam());
  EXPECT_THROW(decode_depth16(bytes, cv::Size(48, 64), GetParam()), std::runtime_error);
  EXPECT_THROW(decode_depth16(bytes, cv::Size(64, 47), GetParam()), std::runtime_error);
}

INSTANTIATE_TEST_SUITE_P(Codecs, DepthCodecTest, ::testing::Values(DepthCodec::kZstd, DepthCodec::kJpegLs),
                         [](const ::testing::TestParamInfo<DepthCodec>& i) {
                           return i.param == DepthCodec::kZstd ? std::string("zstd") : std::string("jpegls");
                         });

}  // namespace
}  // namespace rgbdflow::vdb
