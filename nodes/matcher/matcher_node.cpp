// matcher: each frame's SIFT descriptors matched against the current keyframe (FLANN
// randomised kd-trees or brute force), Lowe's ratio test, mutual check, and keyframe
// selection by the share / number of keyframe features still tracked (section 3.3 of
// the enhanced-mapping method). One Matches per frame; the first is valid = false.
// Threading: stateful (the keyframe and its index, built once): one instance.
//
//   match: { type: matcher, inputs: { features: sift.features }, params: { ratio: 0.8 } }
#include "rgbdflow/features/keyframe_matcher.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class MatcherNode : public Node {
 public:
  static constexpr Input<Features> kFeatures{"features", "features of each frame, in sequence order"};
  static constexpr Output<Matches> kMatches{"matches", "matches against the keyframe, one per frame"};

  static void describe(NodeSpec& s) {
    using M = colour::MatchOptions;
    using K = colour::KeyframeOptions;
    s.doc("FLANN kd-tree matching against the keyframe, ratio test, mutual check, keyframe selection.");
    s.input(kFeatures).output(kMatches);
    s.param(&M::algorithm, "algorithm",
            {{"flann", colour::MatchAlgorithm::kFlann}, {"bf", colour::MatchAlgorithm::kBruteForce}},
            "nearest-neighbour search");
    s.param(&M::kd_trees, "kd_trees", "FLANN randomised kd-trees").range(1, 32);
    s.param(&M::checks, "checks", "FLANN leaves visited per query").range(1, 4096);
    s.param(&M::ratio, "ratio", "Lowe ratio: best < ratio * second best").range(0.1, 1.0);
    s.param(&M::mutual, "mutual", "keep only mutual nearest neighbours");
    s.param(&K::min_tracked_share, "keyframe_share",
            "new keyframe when matches / best matches since the keyframe drop below")
        .range(0, 1);
    s.param(&K::min_tracked, "keyframe_min_tracked", "new keyframe when fewer matches remain; 0 = off")
        .min(0);
    s.param(&K::max_gap, "keyframe_max_gap", "new keyframe after this many frames; 0 = off")
        .min(0)
        .unit("frames");
    s.param(&K::min_gap, "keyframe_min_gap", "never a new keyframe sooner").min(1).unit("frames");
  }

  explicit MatcherNode(const NodeConfig& c)
      : matcher_(c.params.bind<colour::MatchOptions>(), c.params.bind<colour::KeyframeOptions>()) {}

  void process(Context& ctx) override {
    ctx.emit(kMatches, std::make_shared<const Matches>(matcher_.add(ctx.get(kFeatures))));
  }

 private:
  colour::KeyframeMatcher matcher_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::MatcherNode, "matcher")
