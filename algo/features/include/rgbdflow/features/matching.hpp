// Approximate nearest-neighbour descriptor matching (FLANN randomised kd-trees, or
// brute force for comparison), Lowe's ratio test, mutual check, and the keyframe rule
// "a new keyframe when too few reference features are still tracked".
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace cv {
class DescriptorMatcher;
}

namespace rgbdflow::colour {

enum class MatchAlgorithm { kFlann, kBruteForce };

struct MatchOptions {
  MatchAlgorithm algorithm = MatchAlgorithm::kFlann;
  int kd_trees = 4;    ///< FLANN randomised kd-trees
  int checks = 32;     ///< FLANN leaves visited per query (accuracy vs speed)
  double ratio = 0.8;  ///< Lowe ratio: best < ratio * second best
  bool mutual = true;  ///< keep a match only if ref's nearest neighbour in cur is the same
};

/// An index over one descriptor set (the "train" side). Built once per keyframe and
/// reused for every frame matched against it.
class DescriptorIndex {
 public:
  DescriptorIndex(const cv::Mat& descriptors, const MatchOptions& options);
  ~DescriptorIndex();
  DescriptorIndex(const DescriptorIndex&) = delete;
  DescriptorIndex& operator=(const DescriptorIndex&) = delete;

  /// k nearest neighbours of every row of `query` (queryIdx = row, trainIdx = index row).
  [[nodiscard]] std::vector<std::vector<cv::DMatch>> knn(const cv::Mat& query, int k) const;
  [[nodiscard]] int size() const { return descriptors_.rows; }

 private:
  cv::Mat descriptors_;
  cv::Ptr<cv::DescriptorMatcher> matcher_;
};

struct MatchResult {
  /// queryIdx = cur keypoint, trainIdx = ref keypoint, distance = L2.
  std::vector<cv::DMatch> matches;
  int candidates = 0;  ///< cur descriptors queried
  int after_ratio = 0;
  int after_mutual = 0;  ///< = after_ratio when the mutual check is off
};

/// Matches `cur` against the keyframe `ref_index`. With options.mutual, `cur_index`
/// (an index over cur) is required for the reverse query; pass nullptr otherwise.
MatchResult match_descriptors(const DescriptorIndex& ref_index, const cv::Mat& cur,
                              const DescriptorIndex* cur_index, const cv::Mat& ref,
                              const MatchOptions& options);

/// "Still tracked" is measured against the best match count seen since the keyframe
/// (normally the frame right after it), not against all keyframe keypoints: on richly
/// textured images half the SIFT keypoints never repeat even between consecutive frames.
struct KeyframeOptions {
  double min_tracked_share = 0.7;  ///< new keyframe when matches / best matches since the keyframe drop below
  int min_tracked = 0;             ///< ... or when fewer matches than this remain (0 = off)
  int max_gap = 0;                 ///< ... or after this many frames since the keyframe (0 = off)
  int min_gap = 1;                 ///< never sooner than this many frames
};

/// The keyframe rule: `tracked` matches now, `baseline` = the most matches of any frame
/// since the keyframe (this one included), `gap` frames since the keyframe. Returns ""
/// when cur is not a new keyframe, else the reason.
std::string keyframe_reason(int tracked, int baseline, int gap, const KeyframeOptions& options);

}  // namespace rgbdflow::colour
