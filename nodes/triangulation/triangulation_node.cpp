// triangulation: space intersection of the inlier tie points of each keyframe pair in
// the SFM frame (section 3.3 of the enhanced-mapping method), each paired with its depth
// point from the ref keyframe's depth image (eq. 1): the point sets `pauta` (eqs. 3-5)
// and `besl` (eqs. 6-7) consume. Frames and the SFM chain: algo/sfm/README.md.
// One output per valid keyframe pair, nothing for other frames. Threading: one instance.
//
//   tri: { type: triangulation, inputs: { inliers: motion.inliers, pose: motion.pose } }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/sfm_chain.hpp"

namespace rgbdflow {

class TriangulationNode : public Node {
 public:
  static constexpr Input<Matches> kInliers{"inliers", "inlier matches of a keyframe pair"};
  static constexpr Input<RelativePose> kPose{"pose", "colour-camera T_ref_cur, unit translation"};
  static constexpr Output<TiePoints> kTiePoints{"tie_points", "SFM points paired with depth points"};
  static constexpr Output<PointCloud> kCloud{"cloud", "the pair's SFM points, coloured (SFM frame)"};

  static void describe(NodeSpec& s) {
    using C = colour::SfmChainOptions;
    using T = colour::TriangulationOptions;
    using D = colour::DepthLookupOptions;
    s.doc("Triangulates inlier tie points in the SFM frame and pairs them with depth points (eq. 1).");
    s.input(kInliers).input(kPose).output(kTiePoints).output(kCloud);
    s.param(&C::sfm_frame, "sfm_frame", {{"chained", C::Frame::kChained}, {"pair", C::Frame::kPair}},
            "one SFM frame per chain of pairs, or per pair");
    s.param(&T::max_reprojection_px, "max_reprojection_px", "reprojection limit in either view")
        .range(0.01, 100)
        .unit("px");
    s.param(&T::min_angle_deg, "min_angle_deg", "minimum ray intersection angle").range(0, 90).unit("deg");
    s.param(&C::min_common_tracks, "min_common_tracks", "tracks needed to link a pair into the chain").min(1);
    s.param(&C::track_views, "track_views", "keyframes a tracked tie point is intersected from (2: two-view)")
        .range(2, 50);
    s.param(&C::keypoint_offset_px, "keypoint_offset_px", "detector bias subtracted from keypoint x and y")
        .range(-2, 2)
        .unit("px");
    s.param(&C::max_range_sigma, "max_range_sigma",
            "drop tie points with range sigma per px above this share of range")
        .range(0, 1);
    s.param(&C::min_tie_share, "min_tie_share", "the gate keeps at least this share of a pair's tie points")
        .range(0, 1);
    s.param(&T::refine_iterations, "refine_iterations",
            "Gauss-Newton steps on the reprojection error after the DLT")
        .range(0, 50);
    s.param(&D::max_depth_m, "depth_max_m", "farther depth is missing").range(0.1, 100).unit("m");
    s.param(&D::min_depth_m, "depth_min_m", "closer depth is missing").range(0, 10).unit("m");
    s.param(&D::max_rel_step, "max_rel_step", "depth-edge test over 3x3 pixels, share of z").range(0, 1);
  }

  explicit TriangulationNode(const NodeConfig& c)
      : chain_(c.params.bind<colour::SfmChainOptions>(), c.params.bind<colour::TriangulationOptions>(),
               c.params.bind<colour::DepthLookupOptions>()) {}

  void process(Context& ctx) override {
    const auto m = ctx.get(kInliers);
    const auto pose = ctx.get(kPose);
    if (!m || !pose) return;
    auto pair = chain_.add(*m, *pose);
    if (!pair) return;
    if (!pair->warning.empty()) ctx.warn(pair->warning);
    ctx.emit(kTiePoints, std::make_shared<const TiePoints>(std::move(pair->tie_points)));
    ctx.emit(kCloud, std::make_shared<const PointCloud>(std::move(pair->cloud)));
  }

 private:
  colour::SfmChain chain_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TriangulationNode, "triangulation")
