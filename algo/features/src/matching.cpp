// FLANN / brute-force kNN through OpenCV, ratio test and mutual check.
#include "rgbdflow/features/matching.hpp"

#include <cstdio>
#include <stdexcept>

#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

namespace rgbdflow::colour {

DescriptorIndex::DescriptorIndex(const cv::Mat& descriptors, const MatchOptions& o)
    : descriptors_(descriptors) {
  if (!descriptors.empty() && descriptors.type() != CV_32F)
    throw std::invalid_argument("DescriptorIndex: descriptors must be CV_32F");
  if (o.algorithm == MatchAlgorithm::kFlann) {
    matcher_ = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(o.kd_trees),
                                                  cv::makePtr<cv::flann::SearchParams>(o.checks));
  } else {
    matcher_ = cv::makePtr<cv::BFMatcher>(cv::NORM_L2, false);
  }
  if (descriptors_.rows > 0) {
    matcher_->add(std::vector<cv::Mat>{descriptors_});
    // FLANN builds its randomised kd-trees here, once, drawing from the calling thread's
    // cv::theRNG(): its state depends on which runtime worker runs the step and what ran
    // there before, so the trees (and the approximate neighbours) would differ run to
    // run. A fixed state for the build, the thread's own restored after it.
    const cv::RNG saved = cv::theRNG();
    cv::theRNG() = cv::RNG(0x5EED);
    matcher_->train();
    cv::theRNG() = saved;
  }
}

DescriptorIndex::~DescriptorIndex() = default;

std::vector<std::vector<cv::DMatch>> DescriptorIndex::knn(const cv::Mat& query, int k) const {
  std::vector<std::vector<cv::DMatch>> out;
  if (query.rows == 0 || descriptors_.rows == 0) return out;
  matcher_->knnMatch(query, out, k);
  return out;
}

MatchResult match_descriptors(const DescriptorIndex& ref_index, const cv::Mat& cur,
                              const DescriptorIndex* cur_index, const cv::Mat& ref, const MatchOptions& o) {
  MatchResult r;
  r.candidates = cur.rows;
  if (cur.rows == 0 || ref_index.size() == 0) return r;
  const auto knn = ref_index.knn(cur, 2);
  const auto ratio = static_cast<float>(o.ratio);  // OpenCV returns L2 (not squared) for both matchers
  std::vector<cv::DMatch> kept;
  kept.reserve(knn.size());
  for (const auto& nn : knn) {
    if (nn.empty()) continue;
    if (nn.size() >= 2) {
      if (!(nn[0].distance < ratio * nn[1].distance)) continue;
    }
    kept.push_back(nn[0]);
  }
  r.after_ratio = static_cast<int>(kept.size());
  if (!o.mutual) {
    r.after_mutual = r.after_ratio;
    r.matches = std::move(kept);
    return r;
  }
  if (cur_index == nullptr) throw std::invalid_argument("match_descriptors: mutual check needs cur_index");
  // Reverse query only for the ref descriptors that were matched.
  cv::Mat ref_rows(static_cast<int>(kept.size()), ref.cols, CV_32F);
  for (std::size_t i = 0; i < kept.size(); ++i)
    ref.row(kept[i].trainIdx).copyTo(ref_rows.row(static_cast<int>(i)));
  const auto back = cur_index->knn(ref_rows, 1);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (i < back.size() && !back[i].empty() && back[i][0].trainIdx == kept[i].queryIdx)
      r.matches.push_back(kept[i]);
  }
  r.after_mutual = static_cast<int>(r.matches.size());
  return r;
}

std::string keyframe_reason(int tracked, int baseline, int gap, const KeyframeOptions& o) {
  if (gap < o.min_gap) return "";
  char buf[128];
  const double share = baseline > 0 ? static_cast<double>(tracked) / baseline : 0.0;
  if (share < o.min_tracked_share) {
    std::snprintf(buf, sizeof buf, "tracked share %.3f < %.3f", share, o.min_tracked_share);
    return buf;
  }
  if (o.min_tracked > 0 && tracked < o.min_tracked) {
    std::snprintf(buf, sizeof buf, "tracked %d < %d", tracked, o.min_tracked);
    return buf;
  }
  if (o.max_gap > 0 && gap >= o.max_gap) {
    std::snprintf(buf, sizeof buf, "gap %d frames >= %d", gap, o.max_gap);
    return buf;
  }
  return "";
}

}  // namespace rgbdflow::colour
