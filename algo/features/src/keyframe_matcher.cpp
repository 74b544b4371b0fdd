// Matching against the keyframe and the keyframe rule.
#include "rgbdflow/features/keyframe_matcher.hpp"

#include <algorithm>

namespace rgbdflow::colour {

KeyframeMatcher::KeyframeMatcher(const MatchOptions& match, const KeyframeOptions& keyframe)
    : match_(match), keyframe_(keyframe) {}

KeyframeMatcher::~KeyframeMatcher() = default;

Matches KeyframeMatcher::add(const std::shared_ptr<const Features>& cur) {
  Matches m;
  m.cur = cur;
  m.cur_seq = cur->seq;
  m.candidates = static_cast<int>(cur->size());
  if (!cur->detected) {  // skipped by the detector (sift stride): nothing to match, never a keyframe
    m.ref = ref_;
    m.ref_seq = ref_ ? ref_->seq : cur->seq;
    m.valid = false;
    m.status = "not detected (sift stride)";
    return m;
  }
  if (!ref_) {
    m.ref_seq = cur->seq;
    m.keyframe = true;
    m.valid = false;
    m.status = "first keyframe";
    make_keyframe(cur, nullptr);
    return m;
  }
  std::unique_ptr<DescriptorIndex> cur_index;
  if (match_.mutual) cur_index = std::make_unique<DescriptorIndex>(cur->descriptors, match_);
  const auto r = match_descriptors(*ref_index_, cur->descriptors, cur_index.get(), ref_->descriptors, match_);
  m.ref = ref_;
  m.ref_seq = ref_->seq;
  m.after_ratio = r.after_ratio;
  m.after_mutual = r.after_mutual;
  const int tracked = static_cast<int>(r.matches.size());
  best_since_keyframe_ = std::max(best_since_keyframe_, tracked);
  m.tracked_share = best_since_keyframe_ > 0 ? static_cast<double>(tracked) / best_since_keyframe_ : 0.0;
  m.matches.reserve(r.matches.size());
  for (const auto& d : r.matches) m.matches.push_back({d.trainIdx, d.queryIdx, d.distance});
  const int gap = static_cast<int>(cur->seq - ref_->seq);
  m.status = keyframe_reason(tracked, best_since_keyframe_, gap, keyframe_);
  m.keyframe = !m.status.empty();
  if (m.keyframe) make_keyframe(cur, std::move(cur_index));
  return m;
}

void KeyframeMatcher::make_keyframe(const std::shared_ptr<const Features>& f,
                                    std::unique_ptr<DescriptorIndex> index) {
  ref_ = f;
  best_since_keyframe_ = 0;
  ref_index_ = index ? std::move(index) : std::make_unique<DescriptorIndex>(f->descriptors, match_);
}

}  // namespace rgbdflow::colour
