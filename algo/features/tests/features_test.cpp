// Algorithm tier of rgbdflow_features: SIFT on synthetic texture, descriptor matching
// of a shifted image, the keyframe rule and the keyframe matcher.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "textured_image.hpp"
#include "rgbdflow/features/dog.hpp"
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

int octave_of(const cv::KeyPoint& k) {
  const int o = k.octave & 255;
  return o < 128 ? o : (-128 | o);
}

// The native-resolution detector finds OpenCV's keypoints of octaves >= 0 (OpenCV
// builds those from its doubled first octave, so they agree up to interpolation):
// same place, octave, size and orientation, and not many more of its own.
TEST(Dog, FindsOpenCvKeypointsOfTheNativeOctaves) {
  cv::Mat grey;
  cv::cvtColor(test::textured_image(3), grey, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(grey, grey, cv::Size(0, 0), 1.5);  // structure at several scales
  cv::Mat coarse;
  cv::resize(grey, coarse, cv::Size(80, 60), 0, 0, cv::INTER_AREA);
  cv::resize(coarse, coarse, grey.size(), 0, 0, cv::INTER_CUBIC);
  cv::addWeighted(grey, 0.5, coarse, 0.5, 0, grey);
  std::vector<cv::KeyPoint> reference;
  cv::SIFT::create()->detect(grey, reference);
  std::erase_if(reference, [](const cv::KeyPoint& k) { return octave_of(k) < 0; });
  const auto native = detect_dog_keypoints(grey, {});
  ASSERT_GT(reference.size(), 200u);
  EXPECT_LT(native.size(), 1.3 * reference.size());
  EXPECT_GT(native.size(), 0.7 * reference.size());
  std::size_t found = 0;
  for (const auto& r : reference) {
    const float cell = static_cast<float>(1 << octave_of(r));
    found += std::any_of(native.begin(), native.end(), [&](const cv::KeyPoint& n) {
      const float dangle = std::abs(std::remainder(n.angle - r.angle, 360.f));
      return octave_of(n) == octave_of(r) && cv::norm(n.pt - r.pt) < 0.5f * cell &&
             std::abs(n.size / r.size - 1.f) < 0.1f && dangle < 5.f;
    });
  }
  EXPECT_GT(found, 0.8 * reference.size()) << found << " of " << reference.size();
  for (const auto& n : native) ASSERT_GE(octave_of(n), 0);
}

// A Gaussian blob of standard deviation s: the scale-normalised Laplacian peaks at
// sigma = s (Lindeberg), so a keypoint at its centre with size 2 s (+- 15 %).
TEST(Dog, BlobGivesItsCentreAndScale) {
  for (const double s : {3.0, 6.0, 12.0}) {
    cv::Mat img(240, 320, CV_32F, cv::Scalar(60));
    const cv::Point2f centre(151.3f, 117.6f);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        img.at<float>(y, x) +=
            150.f * static_cast<float>(
                        std::exp(-(std::pow(x - centre.x, 2) + std::pow(y - centre.y, 2)) / (2 * s * s)));
    cv::Mat grey;
    img.convertTo(grey, CV_8U);
    const auto kps = detect_dog_keypoints(grey, {});
    ASSERT_FALSE(kps.empty()) << s;
    const auto best = std::max_element(kps.begin(), kps.end(),
                                       [](const auto& a, const auto& b) { return a.response < b.response; });
    EXPECT_LT(cv::norm(best->pt - centre), 0.3) << s;
    EXPECT_NEAR(best->size / 2, s, 0.15 * s) << s;
  }
}

// first_octave 0: native-resolution keypoints, described by OpenCV; fewer than with the
// doubled first octave, and a shifted image matches as consistently.
TEST(Sift, NativeFirstOctaveDescribesAndMatches) {
  SiftOptions native;
  native.first_octave = 0;
  const cv::Mat a = test::textured_image(2);
  cv::Mat b;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 7.0, 0, 1, -4.0);
  cv::warpAffine(a, b, M, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  SiftDetector sift(native);
  const auto fa = sift.detect(a), fb = sift.detect(b);
  ASSERT_GT(fa.keypoints.size(), 300u);
  EXPECT_LT(fa.keypoints.size(), SiftDetector({}).detect(a).keypoints.size());
  EXPECT_EQ(fa.descriptors.rows, static_cast<int>(fa.keypoints.size()));
  EXPECT_EQ(fa.descriptors.type(), CV_32F);
  MatchOptions o;
  DescriptorIndex ia(fa.descriptors, o), ib(fb.descriptors, o);
  const auto m = match_descriptors(ia, fb.descriptors, &ib, fa.descriptors, o);
  ASSERT_GT(m.matches.size(), fa.keypoints.size() / 2);
  int consistent = 0;
  for (const auto& d : m.matches) {
    const cv::Point2f delta = fb.keypoints[d.queryIdx].pt - fa.keypoints[d.trainIdx].pt;
    consistent += std::hypot(delta.x - 7.0, delta.y + 4.0) < 1.0;
  }
  EXPECT_GT(consistent, 0.97 * m.matches.size());
  native.first_octave = 1;
  EXPECT_THROW(SiftDetector{native}, std::invalid_argument);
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
