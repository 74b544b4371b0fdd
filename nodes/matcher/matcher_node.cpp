// matcher: approximate nearest-neighbour matching of each frame's SIFT descriptors
// against the current keyframe (FLANN randomised kd-trees), Lowe's ratio test, mutual
// check, and keyframe selection by the share / number of keyframe features still
// tracked (section 3.3 of the enhanced-mapping method).
//
// Inputs:  features  Features
// Outputs: matches   Matches  one per input frame: (keyframe, frame) with keyframe=true
//                             when the frame becomes the new keyframe; the first frame
//                             gives valid=false, status "first keyframe"
// Params:  algorithm        string "flann"  "flann" (kd-trees) | "bf" (brute force)
//          kd_trees         int    4        FLANN randomised kd-trees
//          checks           int    32       FLANN leaves visited per query
//          ratio            double 0.8      Lowe ratio (best < ratio * second best)
//          mutual           bool   true     keep only mutual nearest neighbours
//          keyframe_share   double 0.7      new keyframe when matches / best matches since the
//                                           keyframe < this (features still tracked)
//          keyframe_min_tracked int 0       ... or fewer matches than this (0 = off)
//          keyframe_max_gap int    0        ... or this many frames after the keyframe (0 = off)
//          keyframe_min_gap int    1        never sooner than this many frames
// Threading: stateful (holds the keyframe and its FLANN index): one instance.
// The keyframe's index is built once and reused for every frame matched against it.
//
//   match:
//     type: matcher
//     inputs: { features: { from: sift.features, queue: 8 } }
//     params: { ratio: 0.8, keyframe_share: 0.5 }
#include <algorithm>
#include <memory>

#include "descriptor_matching.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class MatcherNode : public Node {
 public:
  static constexpr Input<Features> kFeatures{"features", "features of each frame, in sequence order"};
  static constexpr Output<Matches> kMatches{"matches", "matches against the keyframe, one per frame"};

  static void describe(NodeSpec& s) {
    s.doc("FLANN kd-tree matching against the keyframe, ratio test, mutual check, keyframe selection.");
    s.input(kFeatures).output(kMatches);
    s.param("algorithm", "flann", "nearest-neighbour search").choices({"flann", "bf"});
    s.param("kd_trees", 4, "FLANN randomised kd-trees").range(1, 32);
    s.param("checks", 32, "FLANN leaves visited per query").range(1, 4096);
    s.param("ratio", 0.8, "Lowe ratio: best < ratio * second best").range(0.1, 1.0);
    s.param("mutual", true, "keep only mutual nearest neighbours");
    s.param("keyframe_share", 0.7, "new keyframe when matches / best matches since the keyframe drop below")
        .range(0, 1);
    s.param("keyframe_min_tracked", 0, "new keyframe when fewer matches remain; 0 = off").min(0);
    s.param("keyframe_max_gap", 0, "new keyframe after this many frames; 0 = off").min(0).unit("frames");
    s.param("keyframe_min_gap", 1, "never a new keyframe sooner").min(1).unit("frames");
  }

  explicit MatcherNode(const NodeConfig& c) {
    const Params& p = c.params;
    opt_.algorithm = p.get<std::string>("algorithm") == "bf" ? colour::MatchAlgorithm::kBruteForce
                                                             : colour::MatchAlgorithm::kFlann;
    opt_.kd_trees = p.get<int>("kd_trees");
    opt_.checks = p.get<int>("checks");
    opt_.ratio = p.get<double>("ratio");
    opt_.mutual = p.get<bool>("mutual");
    kf_.min_tracked_share = p.get<double>("keyframe_share");
    kf_.min_tracked = p.get<int>("keyframe_min_tracked");
    kf_.max_gap = p.get<int>("keyframe_max_gap");
    kf_.min_gap = p.get<int>("keyframe_min_gap");
  }

  void process(Context& ctx) override {
    const auto cur = ctx.get(kFeatures);
    auto m = std::make_shared<Matches>();
    m->cur = cur;
    m->cur_seq = cur->seq;
    m->candidates = static_cast<int>(cur->size());
    if (!ref_) {
      m->ref_seq = cur->seq;
      m->keyframe = true;
      m->valid = false;
      m->status = "first keyframe";
      make_keyframe(cur, nullptr);
    } else {
      std::unique_ptr<colour::DescriptorIndex> cur_index;
      if (opt_.mutual) cur_index = std::make_unique<colour::DescriptorIndex>(cur->descriptors, opt_);
      const auto r =
          colour::match_descriptors(*ref_index_, cur->descriptors, cur_index.get(), ref_->descriptors, opt_);
      m->ref = ref_;
      m->ref_seq = ref_->seq;
      m->after_ratio = r.after_ratio;
      m->after_mutual = r.after_mutual;
      const int tracked = static_cast<int>(r.matches.size());
      best_since_keyframe_ = std::max(best_since_keyframe_, tracked);
      m->tracked_share = best_since_keyframe_ > 0 ? static_cast<double>(tracked) / best_since_keyframe_ : 0.0;
      m->matches.reserve(r.matches.size());
      for (const auto& d : r.matches) m->matches.push_back({d.trainIdx, d.queryIdx, d.distance});
      const int gap = static_cast<int>(cur->seq - ref_->seq);
      m->status = colour::keyframe_reason(tracked, best_since_keyframe_, gap, kf_);
      m->keyframe = !m->status.empty();
      if (m->keyframe) make_keyframe(cur, std::move(cur_index));
    }
    ctx.emit(kMatches, std::shared_ptr<const Matches>(std::move(m)));
  }

 private:
  void make_keyframe(const std::shared_ptr<const Features>& f,
                     std::unique_ptr<colour::DescriptorIndex> index) {
    ref_ = f;
    best_since_keyframe_ = 0;
    ref_index_ = index ? std::move(index) : std::make_unique<colour::DescriptorIndex>(f->descriptors, opt_);
  }

  colour::MatchOptions opt_;
  colour::KeyframeOptions kf_;
  std::shared_ptr<const Features> ref_;
  std::unique_ptr<colour::DescriptorIndex> ref_index_;
  int best_since_keyframe_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::MatcherNode, "matcher")
