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
//          track_views          int    6     chained: a tie point whose feature was tracked
//                                            through earlier keyframes of the chain is
//                                            intersected from up to this many keyframes
//                                            (Gauss-Newton on the reprojection error in
//                                            all of them, chain poses); 2 = two-view only
//          refine_iterations    int    5     Gauss-Newton steps after the linear DLT (0: DLT)
//          max_range_sigma      double 0.012 a tie point whose predicted range error along its
//                                            ref ray (first-order, per 1 px of image noise, all
//                                            its views) exceeds this share of its range is not
//                                            used as a tie point (0 = off) ...
//          min_tie_share        double 0.3   ... unless fewer than this share of the pair's
//                                            tie points would remain: then the best-
//                                            conditioned share is kept
//          keypoint_offset_px   double 0.25  [px] subtracted from keypoint x and y (OpenCV
//                                            4.6 SIFT upscaling bias, opencv#23123)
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
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <unordered_map>

#include "colour_adapters.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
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
    s.param("track_views", 6, "keyframes a tracked tie point is intersected from (2: two-view)").range(2, 50);
    s.param("keypoint_offset_px", 0.25, "detector bias subtracted from keypoint x and y")
        .range(-2, 2)
        .unit("px");
    s.param("max_range_sigma", 0.012, "drop tie points with range sigma per px above this share of range")
        .range(0, 1);
    s.param("min_tie_share", 0.3, "the gate keeps at least this share of a pair's tie points").range(0, 1);
    s.param("refine_iterations", 5, "Gauss-Newton steps on the reprojection error after the DLT")
        .range(0, 50);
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
    track_views_ = p.get<int>("track_views");
    tri_.refine_iterations = p.get<int>("refine_iterations");
    max_range_sigma_ = p.get<double>("max_range_sigma");
    keypoint_offset_px_ = p.get<double>("keypoint_offset_px");
    min_tie_share_ = p.get<double>("min_tie_share");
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
    for (auto* v : {&ref_px, &cur_px})
      for (auto& q : *v) q -= cv::Point2d(keypoint_offset_px_, keypoint_offset_px_);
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
    if (!linked) {
      anchor_seq_ = m->ref_seq;
      tracks_.clear();
      track_of_cur_.clear();
      kf_T_cam_sfm_.clear();
    }

    auto out = std::make_shared<TiePoints>();
    out->ref_seq = m->ref_seq;
    out->cur_seq = m->cur_seq;
    out->sfm_frame = "sfm/" + std::to_string(anchor_seq_);
    out->depth_frame = "camera";
    Eigen::Isometry3d T_ref_cur = pose->T_ref_cur;
    T_ref_cur.translation() *= scale;
    out->T_sfm_cur = T_sfm_ref * T_ref_cur;
    kf_T_cam_sfm_[m->ref_seq] = T_sfm_ref.inverse();
    kf_T_cam_sfm_[m->cur_seq] = out->T_sfm_cur.inverse();
    const Eigen::Matrix3d K = m->cur->camera.K();
    std::unordered_map<int, int> track_of_cur;  // this pair's cur keypoint -> track
    std::vector<Eigen::Isometry3d> views;
    std::vector<Eigen::Vector2d> view_px;
    struct Candidate {
      Eigen::Vector3d X_sfm, depth;
      double sigma_rel;
    };
    std::vector<Candidate> candidates;  // tie points before the conditioning gate

    const auto depth = colour::colour_depth(m->ref->frame.get(), depth_);
    const cv::Mat* image = m->ref->frame ? &m->ref->frame->color : nullptr;
    auto cloud = std::make_shared<PointCloud>();
    cloud->frame = out->sfm_frame;
    prev_z_cur_.clear();
    for (const auto& q : tri.points) {
      const auto& match = m->matches[static_cast<std::size_t>(q.input)];
      const Eigen::Vector3d X_ref = scale * q.X_ref;
      Eigen::Vector3d X_sfm = T_sfm_ref * X_ref;
      const cv::Point2d& px = ref_px[static_cast<std::size_t>(q.input)];
      const cv::Point2d& px_cur = cur_px[static_cast<std::size_t>(q.input)];
      // Track of this feature through the chain's keyframes (the ref keypoint was the cur
      // keypoint of the previous pair), extended by this pair's cur view.
      int id = -1;
      if (const auto it = track_of_cur_.find(match.ref); it != track_of_cur_.end()) id = it->second;
      if (id >= 0 && tracks_[id].back().first == m->cur_seq) id = -1;  // keypoint matched twice
      if (id < 0) {
        id = next_track_++;
        tracks_[id].push_back({m->ref_seq, Eigen::Vector2d(px.x, px.y)});
      }
      auto& obs = tracks_[id];
      obs.push_back({m->cur_seq, Eigen::Vector2d(px_cur.x, px_cur.y)});
      if (obs.size() > static_cast<std::size_t>(track_views_))
        obs.erase(obs.begin(), obs.end() - track_views_);
      track_of_cur[match.cur] = id;
      views.clear();
      view_px.clear();
      if (obs.size() >= 3) {
        for (const auto& [seq, uv] : obs) {
          views.push_back(kf_T_cam_sfm_.at(seq));
          view_px.push_back(uv);
        }
        Eigen::Vector3d X = X_sfm;
        double worst = 0;
        // Multi-view point only if it fits every view as well as the two-view one must.
        if (colour::refine_point(views, view_px, K, std::max(1, tri_.refine_iterations), X, &worst) &&
            worst <= tri_.max_reprojection_px) {
          X_sfm = X;
        } else {
          views.clear();
        }
      }
      if (views.empty()) views = {kf_T_cam_sfm_.at(m->ref_seq), kf_T_cam_sfm_.at(m->cur_seq)};
      const auto D = depth ? depth->point_depth(px.x, px.y) : std::nullopt;
      if (D) {
        double sigma_rel = 0;  // predicted range sigma per px, share of the range
        if (max_range_sigma_ > 0) {
          const Eigen::Vector3d c_ref = T_sfm_ref.translation();
          std::size_t from = 0;  // the ref keyframe's view
          for (std::size_t j = 0; j < views.size(); ++j)
            if ((views[j].inverse().translation() - c_ref).norm() < 1e-12) from = j;
          sigma_rel = colour::range_sigma_per_px(views, K, X_sfm, from) / (X_sfm - c_ref).norm();
        }
        candidates.push_back({X_sfm, *D, sigma_rel});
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
      prev_z_cur_[match.cur] = (out->T_sfm_cur.inverse() * X_sfm).z();
    }
    // Conditioning gate: tie points whose predicted range sigma exceeds max_range_sigma,
    // but never fewer than the best-conditioned min_tie_share of the pair's candidates.
    double gate = std::numeric_limits<double>::infinity();
    if (max_range_sigma_ > 0 && !candidates.empty()) {
      std::vector<double> s;
      s.reserve(candidates.size());
      for (const auto& c : candidates) s.push_back(c.sigma_rel);
      const auto k = static_cast<std::size_t>(std::ceil(min_tie_share_ * static_cast<double>(s.size())));
      const auto at = s.begin() + static_cast<std::ptrdiff_t>(std::clamp<std::size_t>(k, 1, s.size()) - 1);
      std::nth_element(s.begin(), at, s.end());
      gate = std::max(max_range_sigma_, *at);
    }
    for (const auto& c : candidates)
      if (c.sigma_rel <= gate) {
        out->sfm.push_back(c.X_sfm);
        out->depth.push_back(c.depth);
      }
    // Keep only the tracks that can continue (seen in this pair's cur keyframe) and the
    // keyframe poses they still refer to.
    for (auto it = tracks_.begin(); it != tracks_.end();) {
      if (it->second.back().first != m->cur_seq)
        it = tracks_.erase(it);
      else
        ++it;
    }
    track_of_cur_ = std::move(track_of_cur);
    std::uint64_t oldest = m->cur_seq;
    for (const auto& [tid, o] : tracks_) oldest = std::min(oldest, o.front().first);
    for (auto it = kf_T_cam_sfm_.begin(); it != kf_T_cam_sfm_.end();)
      it = it->first < oldest ? kf_T_cam_sfm_.erase(it) : std::next(it);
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
  int track_views_ = 6;
  double max_range_sigma_ = 0.012;
  double keypoint_offset_px_ = 0.25;
  double min_tie_share_ = 0.3;
  int next_track_ = 0;
  std::unordered_map<int, std::vector<std::pair<std::uint64_t, Eigen::Vector2d>>> tracks_;  // (keyframe, px)
  std::unordered_map<int, int> track_of_cur_;                // previous pair's cur keypoint -> track
  std::map<std::uint64_t, Eigen::Isometry3d> kf_T_cam_sfm_;  // chain keyframe -> T_colour_sfm
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::TriangulationNode, "triangulation")
