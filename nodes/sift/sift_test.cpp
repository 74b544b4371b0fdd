// The sift node through its plugin: features per frame of ray-cast frames, the
// process-wide OpenCV thread setting, and texture-less frames.
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/core/utility.hpp>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"
#include "camera_header.hpp"

namespace rgbdflow {

using test::camera_header;
namespace {

void run(Harness& h, const std::vector<RgbdFrame>& frames) {
  for (const auto& f : frames) h.push("frame", f, camera_header(f.index));
  h.run();
}

TEST(SiftNode, GivesFeaturesPerFrame) {
  const auto frames = colour::testing::render(7);
  Harness h("sift");
  run(h, frames);
  const auto features = h.outputs<Features>("features");
  ASSERT_EQ(features.size(), frames.size());
  for (std::size_t i = 0; i < features.size(); ++i) {
    const auto& f = features[i];
    ASSERT_TRUE(f);
    EXPECT_EQ(f->seq, i);
    EXPECT_EQ(h.packets("features")[i].header().seq, i);
    EXPECT_GT(f->size(), 500u);
    EXPECT_EQ(f->descriptors.rows, static_cast<int>(f->size()));
    EXPECT_EQ(f->descriptors.type(), CV_32F);
    EXPECT_EQ(f->image_width, 640);
    ASSERT_TRUE(f->frame);
    EXPECT_EQ(f->frame->index, i);
    EXPECT_DOUBLE_EQ(f->camera.fx, 525.0);
  }
}

TEST(SiftNode, StrideDetectsEveryNthFrameAndPassesTheOthers) {
  const auto frames = colour::testing::render(7);
  Harness h("sift", {{"stride", std::int64_t{3}}});
  run(h, frames);
  const auto features = h.outputs<Features>("features");
  ASSERT_EQ(features.size(), frames.size());
  for (std::size_t i = 0; i < features.size(); ++i) {
    EXPECT_EQ(features[i]->seq, i);
    EXPECT_EQ(features[i]->detected, i % 3 == 0) << i;
    if (i % 3 == 0) {
      EXPECT_GT(features[i]->size(), 500u) << i;
    } else {
      EXPECT_EQ(features[i]->size(), 0u) << i;
      EXPECT_EQ(features[i]->descriptors.cols, 128) << i;
    }
    ASSERT_TRUE(features[i]->frame);
  }
  EXPECT_TRUE(h.warnings().empty()) << "a skipped frame is not a texture-less one";
}

TEST(SiftNode, GateInputReplacesTheStride) {
  const auto frames = colour::testing::render(5);
  Harness h("sift", {{"stride", std::int64_t{2}}});
  for (const auto& f : frames) {
    DetectDecision d;
    d.seq = f.index;
    d.detect = f.index == 1 || f.index == 4;  // not the stride's 0, 2, 4
    h.push("frame", f, camera_header(f.index));
    h.push("gate", d, camera_header(f.index));
  }
  h.run();
  const auto features = h.outputs<Features>("features");
  ASSERT_EQ(features.size(), frames.size());
  for (std::size_t i = 0; i < features.size(); ++i) {
    EXPECT_EQ(features[i]->detected, i == 1 || i == 4) << i;
    EXPECT_EQ(features[i]->size() > 500u, i == 1 || i == 4) << i;
  }
}

TEST(SiftNode, FirstOctaveZeroDetectsAtNativeResolution) {
  const auto frames = colour::testing::render(2);
  Harness doubled("sift"), native("sift", {{"first_octave", std::int64_t{0}}});
  run(doubled, frames);
  run(native, frames);
  const auto a = doubled.outputs<Features>("features"), b = native.outputs<Features>("features");
  ASSERT_EQ(b.size(), frames.size());
  const auto from_doubled = [](const Features& f) {  // octave -1: low byte 255
    return std::count_if(f.keypoints.begin(), f.keypoints.end(),
                         [](const cv::KeyPoint& k) { return (k.octave & 255) == 255; });
  };
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_GT(from_doubled(*a[i]), 10) << i;
    EXPECT_EQ(from_doubled(*b[i]), 0) << i;
    EXPECT_GT(b[i]->size(), 200u) << i;
    EXPECT_EQ(b[i]->descriptors.rows, static_cast<int>(b[i]->size())) << i;
  }
}

TEST(SiftNode, CvThreadsParam) {
  const int before = cv::getNumThreads();
  cv::setNumThreads(2);
  { Harness h("sift"); }  // one instance, cv_threads 0 (auto): OpenCV's setting is left alone
  EXPECT_EQ(cv::getNumThreads(), 2);
  { Harness h("sift", {{"cv_threads", 1}}); }
  EXPECT_EQ(cv::getNumThreads(), 1);
  cv::setNumThreads(2);
  { Harness h("sift", {{"cv_threads", -1}}); }
  EXPECT_EQ(cv::getNumThreads(), 2);
  cv::setNumThreads(before);
}

TEST(SiftNode, NoTextureGivesEmptyFeaturesAndAWarningPerFrame) {
  Harness h("sift");
  run(h, colour::testing::render(3, true, /*textured=*/false));
  EXPECT_EQ(h.warnings().size(), 3u);
  const auto features = h.outputs<Features>("features");
  ASSERT_EQ(features.size(), 3u);
  for (const auto& f : features) EXPECT_EQ(f->size(), 0u);
}

}  // namespace
}  // namespace rgbdflow
