// The keyframe matcher of the colour-motion stage: every frame's features matched
// against the current keyframe (whose index is built once), and the keyframe rule
// deciding when the frame becomes the new keyframe (section 3.3).
#pragma once

#include <memory>

#include "rgbdflow/features/matching.hpp"
#include "rgbdflow/types/features.hpp"

namespace rgbdflow::colour {

/// Holds the keyframe, its descriptor index and the best match count since it.
class KeyframeMatcher {
 public:
  KeyframeMatcher(const MatchOptions& match, const KeyframeOptions& keyframe);
  ~KeyframeMatcher();
  KeyframeMatcher(const KeyframeMatcher&) = delete;
  KeyframeMatcher& operator=(const KeyframeMatcher&) = delete;

  /// Matches `cur` against the keyframe. The first frame becomes the keyframe and gives
  /// valid = false, status "first keyframe"; later frames give the matches, the
  /// statistics and, when the keyframe rule fires, keyframe = true with the reason.
  [[nodiscard]] Matches add(const std::shared_ptr<const Features>& cur);

  [[nodiscard]] const std::shared_ptr<const Features>& keyframe() const { return ref_; }

 private:
  void make_keyframe(const std::shared_ptr<const Features>& f, std::unique_ptr<DescriptorIndex> index);

  MatchOptions match_;
  KeyframeOptions keyframe_;
  std::shared_ptr<const Features> ref_;
  std::unique_ptr<DescriptorIndex> ref_index_;
  int best_since_keyframe_ = 0;
};

}  // namespace rgbdflow::colour
