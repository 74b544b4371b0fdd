// Algorithm tier of rgbdflow_features: SIFT on synthetic texture, descriptor matching
// of a shifted image, the keyframe rule and the keyframe matcher.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "textured_image.hpp"
#include "rgbdflow/features/keyframe_matcher.hpp"
#include "rgbdflow/features/matching.hpp"
#include "rgbdflow/features/sift.hpp"

namespace rgbdflow::colour {
namespace {

TEST(Sift, TexturedImageGivesThousandsUniformNone) {
  SiftDetector sift({});
  const auto r = sift.detect(test::textured_image(1));
  EXPECT_GT(r.keypoints.size(), 1000u);
  EXPECT_EQ(r.descriptors.rows, static_cast<int>(r.keypoints.size()));
  EXPECT_EQ(r.descriptors.type(), CV_32F);
  const auto flat = sift.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)));
  EXPECT_TRUE(flat.keypoints.empty());
  EXPECT_FALSE(flat.status.empty());
  EXPECT_FALSE(sift.detect(cv::Mat()).status.empty());
  SiftOptions capped;
  capped.n_features = 200;
  EXPECT_LE(SiftDetector(capped).detect(test::textured_image(1)).keypoints.size(), 210u);
}

TEST(Matcher, ShiftedImageMatchesConsistently) {
  const cv::Mat a = test::textured_image(2);
  cv::Mat b;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 7.0, 0, 1, -4.0);
  cv::warpAffine(a, b, M, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  SiftDetector sift({});
  const auto fa = sift.detect(a), fb = sift.detect(b);
  for (bool mutual : {false, true}) {
    for (auto algo : {MatchAlgorithm::kFlann, MatchAlgorithm::kBruteForce}) {
      MatchOptions o;
      o.mutual = mutual;
      o.algorithm = algo;
      DescriptorIndex ia(fa.descriptors, o), ib(fb.descriptors, o);
      const auto m = match_descriptors(ia, fb.descriptors, &ib, fa.descriptors, o);
      EXPECT_EQ(m.candidates, fb.descriptors.rows);
      EXPECT_LE(m.after_mutual, m.after_ratio);
      EXPECT_EQ(static_cast<int>(m.matches.size()), m.after_mutual);
      ASSERT_GT(m.matches.size(), fa.keypoints.size() / 2);
      int consistent = 0;
      for (const auto& d : m.matches) {
        const cv::Point2f delta = fb.keypoints[d.queryIdx].pt - fa.keypoints[d.trainIdx].pt;
        consistent += std::hypot(delta.x - 7.0, delta.y + 4.0) < 1.0;
      }
      EXPECT_GT(consistent, 0.97 * m.matches.size()) << "mutual " << mutual;
    }
  }
}

TEST(Matcher, EmptyDescriptorsGiveNoMatches) {
  MatchOptions o;
  cv::Mat none(0, 128, CV_32F);
  DescriptorIndex i(none, o);
  const auto m = match_descriptors(i, none, &i, none, o);
  EXPECT_TRUE(m.matches.empty());
}

TEST(Keyframe, Rule) {
  KeyframeOptions o;
  o.min_tracked_share = 0.5;
  o.min_tracked = 100;
  o.max_gap = 10;
  EXPECT_EQ(keyframe_reason(600, 1000, 1, o), "");
  EXPECT_NE(keyframe_reason(400, 1000, 1, o), "");
  EXPECT_NE(keyframe_reason(90, 150, 1, o), "");
  EXPECT_NE(keyframe_reason(900, 1000, 10, o), "");
  o.min_gap = 3;
  EXPECT_EQ(keyframe_reason(0, 1000, 2, o), "");
}

}  // namespace
}  // namespace rgbdflow::colour

namespace rgbdflow::colour {
namespace {

std::shared_ptr<const Features> features_of(const SiftDetector& sift, const cv::Mat& image,
                                            std::uint64_t seq) {
  auto f = std::make_shared<Features>();
  SiftResult r = sift.detect(image);
  f->keypoints = std::move(r.keypoints);
  f->descriptors = r.descriptors;
  f->seq = seq;
  return f;
}

// Frames 0..4, each shifted 2 px further; the keyframe rule fires after 2 frames.
TEST(KeyframeMatcher, FirstFrameThenMatchesAgainstTheKeyframeUntilTheRuleFires) {
  const cv::Mat base = test::textured_image(4);
  SiftDetector sift({});
  KeyframeOptions k;
  k.min_tracked_share = 0.0;
  k.max_gap = 2;
  KeyframeMatcher matcher({}, k);
  std::vector<Matches> out;
  for (int i = 0; i < 5; ++i) {
    cv::Mat img;
    const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 2.0 * i, 0, 1, 0);
    cv::warpAffine(base, img, M, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    out.push_back(matcher.add(features_of(sift, img, static_cast<std::uint64_t>(i))));
  }
  EXPECT_FALSE(out[0].valid);
  EXPECT_EQ(out[0].status, "first keyframe");
  EXPECT_TRUE(out[0].keyframe);
  EXPECT_EQ(out[0].ref, nullptr);
  const std::vector<std::uint64_t> ref = {0, 0, 0, 2, 2};
  const std::vector<bool> keyframe = {true, false, true, false, true};
  for (std::size_t i = 1; i < out.size(); ++i) {
    EXPECT_TRUE(out[i].valid) << i;
    EXPECT_EQ(out[i].ref_seq, ref[i]) << i;
    EXPECT_EQ(out[i].keyframe, keyframe[i]) << i << " " << out[i].status;
    ASSERT_TRUE(out[i].ref);
    EXPECT_EQ(out[i].ref->seq, ref[i]);
    EXPECT_EQ(static_cast<int>(out[i].matches.size()), out[i].after_mutual);
    EXPECT_GT(out[i].matches.size(), 300u);
    EXPECT_GT(out[i].tracked_share, 0.5);
    EXPECT_LE(out[i].tracked_share, 1.0);
    // Every match moves by the shift between the two frames.
    const double dx = 2.0 * static_cast<double>(out[i].cur_seq - out[i].ref_seq);
    int consistent = 0;
    for (const auto& m : out[i].matches) {
      const cv::Point2f d = out[i].cur->keypoints[m.cur].pt - out[i].ref->keypoints[m.ref].pt;
      consistent += std::hypot(d.x - dx, d.y) < 1.0;
    }
    EXPECT_GT(consistent, 0.97 * out[i].matches.size()) << i;
  }
  EXPECT_EQ(matcher.keyframe()->seq, 4u);
}

// Frames the detector skipped (sift stride) pass as invalid, never become a keyframe and
// leave the keyframe and its match baseline alone: the detected frames give the same
// matches and keyframes as a run without the skipped ones.
TEST(KeyframeMatcher, SkippedFramesAreInvalidAndNeverKeyframes) {
  const cv::Mat base = test::textured_image(4);
  SiftDetector sift({});
  KeyframeOptions k;
  k.min_tracked_share = 0.0;
  k.max_gap = 4;
  KeyframeMatcher matcher({}, k);
  std::vector<Matches> out;
  for (int i = 0; i < 9; ++i) {
    if (i % 2 == 0) {
      cv::Mat img;
      const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 2.0 * i, 0, 1, 0);
      cv::warpAffine(base, img, M, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
      out.push_back(matcher.add(features_of(sift, img, static_cast<std::uint64_t>(i))));
    } else {
      auto f = std::make_shared<Features>();
      f->seq = static_cast<std::uint64_t>(i);
      f->detected = false;
      out.push_back(matcher.add(f));
    }
  }
  const std::vector<std::uint64_t> ref = {0, 0, 0, 0, 0, 4, 4, 4, 4};
  const std::vector<bool> keyframe = {true, false, false, false, true, false, false, false, true};
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].ref_seq, ref[i]) << i;
    EXPECT_EQ(out[i].keyframe, keyframe[i]) << i << " " << out[i].status;
    if (i % 2 == 1) {
      EXPECT_FALSE(out[i].valid) << i;
      EXPECT_EQ(out[i].status, "not detected (sift stride)");
      EXPECT_TRUE(out[i].matches.empty());
    } else if (i > 0) {
      EXPECT_TRUE(out[i].valid) << i;
      EXPECT_GT(out[i].matches.size(), 300u) << i;
    }
  }
  EXPECT_EQ(matcher.keyframe()->seq, 8u);
}

// Detecting on a half-size image gives keypoints in full-resolution pixels: the same
// shifted-image matches move by the full-resolution shift.
TEST(Sift, ImageScaleGivesFullResolutionKeypoints) {
  const cv::Mat a = test::textured_image(2);
  cv::Mat b;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 8.0, 0, 1, -6.0);
  cv::warpAffine(a, b, M, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  SiftOptions half;
  half.image_scale = 0.5;
  const SiftDetector sift(half);
  const auto fa = sift.detect(a), fb = sift.detect(b);
  const auto full = SiftDetector({}).detect(a);
  EXPECT_LT(fa.keypoints.size(), full.keypoints.size());
  ASSERT_GT(fa.keypoints.size(), 200u);
  float max_x = 0;
  for (const auto& k : fa.keypoints) max_x = std::max(max_x, k.pt.x);
  EXPECT_GT(max_x, 600.f) << "keypoints span the full-resolution image";
  MatchOptions o;
  DescriptorIndex ia(fa.descriptors, o), ib(fb.descriptors, o);
  const auto m = match_descriptors(ia, fb.descriptors, &ib, fa.descriptors, o);
  ASSERT_GT(m.matches.size(), 100u);
  int consistent = 0;
  for (const auto& d : m.matches) {
    const cv::Point2f delta = fb.keypoints[d.queryIdx].pt - fa.keypoints[d.trainIdx].pt;
    consistent += std::hypot(delta.x - 8.0, delta.y + 6.0) < 1.0;
  }
  EXPECT_GT(consistent, 0.95 * m.matches.size());
  SiftOptions bad;
  bad.image_scale = 1.5;
  EXPECT_THROW(SiftDetector{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace rgbdflow::colour
