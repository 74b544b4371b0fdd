// triangulation: space intersection of the inlier tie points of each keyframe pair in
// the SFM frame (section 3.3 of the enhanced-mapping method), each paired with its
// depth point back-projected from the ref keyframe's depth image (eq. 1) through the
// depth-to-colour extrinsics: the two corresponding point sets that `pauta` (scale,
// eqs. 3-5) and `besl` (rigid transform, eqs. 6-7) consume.
//
// Inputs:  inliers  Matches       five_point.inliers (keyframe pairs carry valid=true)
//          pose     RelativePose  five_point.pose (colour camera, unit translation)
// Outputs: tie_points TiePoints   one per valid keyframe pair; nothing for other frames
//                                 (seq joins downstream are released by the runtime)
//          cloud      PointCloud  the same pair's SFM points (sfm + sfm_only), frame =
//                                 sfm_frame, coloured from the ref image (for a ply sink)
// The SFM frame (see README.md):
//   sfm_frame: chained (default) - the colour camera of the first keyframe of a chain,
//     its first pair's baseline = 1 unit. Each new pair (k, k+1) is scaled into the
//     chain by the median depth ratio of the features of keyframe k triangulated by
//     both (k-1, k) and (k, k+1). When too few tracks are common, or a pair is
//     missing, a new chain starts at the pair's ref keyframe: TiePoints::sfm_frame
//     names the chain, "sfm/<seq of its first keyframe>".
//   sfm_frame: pair - every pair is its own SFM frame: ref colour camera, unit
//     baseline (sfm_frame "sfm/<ref_seq>").
//   TiePoints::sfm and sfm_only: SFM frame; TiePoints::depth: metric, the DEPTH camera
//   frame of the ref keyframe (ref_seq); T_sfm_cur: colour camera of cur in the SFM
//   frame (translation in SFM units).
// Params:  sfm_frame            string "chained"  | "pair"
//          max_reprojection_px  double 2.0   [px] reprojection limit in either view
//          min_angle_deg        double 0.25  [deg] minimum ray intersection angle
//          min_common_tracks    int    15    tracks needed to link a pair into the chain
//          depth_max_m          double 10.0  [m] farther depth is missing (point -> sfm_only)
//          depth_min_m          double 0.1   [m]
//          max_rel_step         double 0.05  depth edge test over the 3x3 neighbourhood, share of z
// Threading: stateful (chain): one instance.
//
//   tri:
//     type: triangulation
//     inputs: { inliers: motion.inliers, pose: motion.pose }
//     params: { sfm_frame: chained }
#include <algorithm>
#include <cmath>
#include <memory>
#include <unordered_map>

#include "colour_adapters.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/sfm.hpp"
#include "triangulation.hpp"

namespace rgbdflow {

class TriangulationNode : public Node {
 public:
  static constexpr Input<Matches> kInliers{"inliers", "inlier matches of a keyframe pair"};
  static constexpr Input<RelativePose> kPose{"pose", "colour-camera T_ref_cur, unit translation"};
  static constexpr Output<TiePoints> kTiePoints{"tie_points", "SFM points paired with depth points"};
  static constexpr Output<PointCloud> kCloud{"cloud", "the pair's SFM points, coloured (SFM frame)"};

  static void describe(NodeSpec& s) {
    s.doc("Triangulates inlier tie points in the SFM frame and pairs them with depth points (eq. 1).");
    s.input(kInliers).input(kPose).output(kTiePoints).output(kCloud);
    s.param("sfm_frame", "chained", "one SFM frame per chain of pairs, or per pair")
        .choices({"chained", "pair"});
    s.param("max_reprojection_px", 2.0, "reprojection limit in either view").range(0.01, 100).unit("px");
    s.param("min_angle_deg", 0.25, "minimum ray intersection angle").range(0, 90).unit("deg");
    s.param("min_common_tracks", 15, "tracks needed to link a pair into the chain").min(1);
    s.param("depth_max_m", 10.0, "farther depth is missing").range(0.1, 100).unit("m");
    s.param("depth_min_m", 0.1, "closer depth is missing").range(0, 10).unit("m");
    s.param("max_rel_step", 0.05, "depth-edge test over 3x3 pixels, share of z").range(0, 1);
  }

  explicit TriangulationNode(const NodeConfig& c) {
    const Params& p = c.params;
    chained_ = p.get<std::string>("sfm_frame") == "chained";
    tri_.max_reprojection_px = p.get<double>("max_reprojection_px");
    tri_.min_angle_deg = p.get<double>("min_angle_deg");
    min_common_ = p.get<int>("min_common_tracks");
    depth_.max_depth_m = p.get<double>("depth_max_m");
    depth_.min_depth_m = p.get<double>("depth_min_m");
    depth_.max_rel_step = p.get<double>("max_rel_step");
  }

  void process(Context& ctx) override {
    const auto m = ctx.get(kInliers);
    const auto pose = ctx.get(kPose);
    if (!m || !pose || !m->valid || !pose->valid || !m->keyframe || !m->ref || !m->cur) return;
    std::vector<cv::Point2d> ref_px, cur_px;
    colour::matched_pixels(*m, ref_px, cur_px);
    const Eigen::Isometry3d T_cur_ref = pose->T_ref_cur.inverse();
    const colour::TriangulationResult tri =
        colour::triangulate(ref_px, cur_px, m->cur->camera.K(), T_cur_ref, tri_);

    // Link into the chain (scale and pose of the ref keyframe in the SFM frame).
    std::unordered_map<int, double> z_ref;  // ref keypoint -> depth along ref axis, pair units
    for (const auto& q : tri.points) z_ref[m->matches[static_cast<std::size_t>(q.input)].ref] = q.X_ref.z();
    double scale = 1.0;
    Eigen::Isometry3d T_sfm_ref = Eigen::Isometry3d::Identity();
    bool linked = false;
    if (chained_ && have_prev_ && prev_cur_seq_ == m->ref_seq) {
      const colour::ScaleLink link = colour::link_scale(prev_z_cur_, z_ref, min_common_);
      if (link.valid) {
        scale = link.scale;
        T_sfm_ref = T_sfm_prev_cur_;
        linked = true;
      } else {
        ctx.warn("pair " + std::to_string(m->ref_seq) + "->" + std::to_string(m->cur_seq) + ": " +
                 std::to_string(link.common) + " common tracks, new SFM chain");
      }
    }
    if (!linked) anchor_seq_ = m->ref_seq;

    auto out = std::make_shared<TiePoints>();
    out->ref_seq = m->ref_seq;
    out->cur_seq = m->cur_seq;
    out->sfm_frame = "sfm/" + std::to_string(anchor_seq_);
    out->depth_frame = "camera";
    Eigen::Isometry3d T_ref_cur = pose->T_ref_cur;
    T_ref_cur.translation() *= scale;
    out->T_sfm_cur = T_sfm_ref * T_ref_cur;

    const auto depth = colour::colour_depth(m->ref->frame.get(), depth_);
    const cv::Mat* image = m->ref->frame ? &m->ref->frame->color : nullptr;
    auto cloud = std::make_shared<PointCloud>();
    cloud->frame = out->sfm_frame;
    prev_z_cur_.clear();
    for (const auto& q : tri.points) {
      const Eigen::Vector3d X_ref = scale * q.X_ref;
      const Eigen::Vector3d X_sfm = T_sfm_ref * X_ref;
      const cv::Point2d& px = ref_px[static_cast<std::size_t>(q.input)];
      const auto D = depth ? depth->point_depth(px.x, px.y) : std::nullopt;
      if (D) {
        out->sfm.push_back(X_sfm);
        out->depth.push_back(*D);
      } else {
        out->sfm_only.push_back(X_sfm);
      }
      cloud->points.push_back(X_sfm.cast<float>());
      if (image != nullptr && !image->empty()) {
        const int u = std::clamp(static_cast<int>(std::lround(px.x)), 0, image->cols - 1);
        const int v = std::clamp(static_cast<int>(std::lround(px.y)), 0, image->rows - 1);
        const cv::Vec3b bgr = image->at<cv::Vec3b>(v, u);
        cloud->colors.push_back({bgr[2], bgr[1], bgr[0]});
      }
      const Eigen::Vector3d X_cur = T_ref_cur.inverse() * X_ref;
      prev_z_cur_[m->matches[static_cast<std::size_t>(q.input)].cur] = X_cur.z();
    }
    have_prev_ = true;
    prev_cur_seq_ = m->cur_seq;
    T_sfm_prev_cur_ = out->T_sfm_cur;
    ctx.emit(kTiePoints, std::shared_ptr<const TiePoints>(std::move(out)));
    ctx.emit(kCloud, std::shared_ptr<const PointCloud>(std::move(cloud)));
  }

 private:
  bool chained_ = true;
  colour::TriangulationOptions tri_;
  colour::DepthLookupOptions depth_;
  int min_common_ = 15;
  bool have_prev_ = false;
  std::uint64_t prev_cur_seq_ = 0, anchor_seq_ = 0;
  Eigen::Isometry3d T_sfm_prev_cur_ = Eigen::Isometry3d::Identity();
  std::unordered_map<int, double> prev_z_cur_;  // cur keypoint -> depth along cur axis, SFM units
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TriangulationNode, "triangulation")
