// Triangulation of keyframe pairs into one SFM frame per chain (see sfm_chain.hpp).
#include "rgbdflow/sfm/sfm_chain.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "rgbdflow/sfm/keyframe_motion.hpp"

namespace rgbdflow::colour {

SfmChain::SfmChain(const SfmChainOptions& options, const TriangulationOptions& triangulation,
                   const DepthLookupOptions& depth)
    : o_(options), tri_(triangulation), depth_(depth) {}

std::optional<SfmPair> SfmChain::add(const Matches& m, const RelativePose& pose) {
  if (!m.valid || !pose.valid || !m.keyframe || !m.ref || !m.cur) return std::nullopt;
  std::vector<cv::Point2d> ref_px, cur_px;
  matched_pixels(m, ref_px, cur_px);
  for (auto* v : {&ref_px, &cur_px})
    for (auto& q : *v) q -= cv::Point2d(o_.keypoint_offset_px, o_.keypoint_offset_px);
  const Eigen::Isometry3d T_cur_ref = pose.T_ref_cur.inverse();
  const TriangulationResult tri = triangulate(ref_px, cur_px, m.cur->camera.K(), T_cur_ref, tri_);
  SfmPair result;

  // Link into the chain (scale and pose of the ref keyframe in the SFM frame).
  std::unordered_map<int, double> z_ref;  // ref keypoint -> depth along ref axis, pair units
  for (const auto& q : tri.points) z_ref[m.matches[static_cast<std::size_t>(q.input)].ref] = q.X_ref.z();
  double scale = 1.0;
  Eigen::Isometry3d T_sfm_ref = Eigen::Isometry3d::Identity();
  bool linked = false;
  if (o_.sfm_frame == SfmChainOptions::Frame::kChained && have_prev_ && prev_cur_seq_ == m.ref_seq) {
    const ScaleLink link = link_scale(prev_z_cur_, z_ref, o_.min_common_tracks);
    if (link.valid) {
      scale = link.scale;
      T_sfm_ref = T_sfm_prev_cur_;
      linked = true;
    } else {
      result.warning = "pair " + std::to_string(m.ref_seq) + "->" + std::to_string(m.cur_seq) + ": " +
                       std::to_string(link.common) + " common tracks, new SFM chain";
    }
  }
  if (!linked) {
    anchor_seq_ = m.ref_seq;
    tracks_.clear();
    track_of_cur_.clear();
    kf_T_cam_sfm_.clear();
  }

  TiePoints& out = result.tie_points;
  out.ref_seq = m.ref_seq;
  out.cur_seq = m.cur_seq;
  out.sfm_frame = frame_name();
  out.depth_frame = "camera";
  Eigen::Isometry3d T_ref_cur = pose.T_ref_cur;
  T_ref_cur.translation() *= scale;
  out.T_sfm_cur = T_sfm_ref * T_ref_cur;
  kf_T_cam_sfm_[m.ref_seq] = T_sfm_ref.inverse();
  kf_T_cam_sfm_[m.cur_seq] = out.T_sfm_cur.inverse();
  const Eigen::Matrix3d K = m.cur->camera.K();
  std::unordered_map<int, int> track_of_cur;  // this pair's cur keypoint -> track
  std::vector<Eigen::Isometry3d> views;
  std::vector<Eigen::Vector2d> view_px;
  struct Candidate {
    Eigen::Vector3d X_sfm, depth;
    double sigma_rel;
  };
  std::vector<Candidate> candidates;  // tie points before the conditioning gate

  const auto depth = colour_depth(m.ref->frame.get(), depth_);
  const cv::Mat* image = m.ref->frame ? &m.ref->frame->color : nullptr;
  PointCloud& cloud = result.cloud;
  cloud.frame = out.sfm_frame;
  prev_z_cur_.clear();
  for (const auto& q : tri.points) {
    const auto& match = m.matches[static_cast<std::size_t>(q.input)];
    const Eigen::Vector3d X_ref = scale * q.X_ref;
    Eigen::Vector3d X_sfm = T_sfm_ref * X_ref;
    const cv::Point2d& px = ref_px[static_cast<std::size_t>(q.input)];
    const cv::Point2d& px_cur = cur_px[static_cast<std::size_t>(q.input)];
    // Track of this feature through the chain's keyframes (the ref keypoint was the cur
    // keypoint of the previous pair), extended by this pair's cur view.
    int id = -1;
    if (const auto it = track_of_cur_.find(match.ref); it != track_of_cur_.end()) id = it->second;
    if (id >= 0 && tracks_[id].back().first == m.cur_seq) id = -1;  // keypoint matched twice
    if (id < 0) {
      id = next_track_++;
      tracks_[id].push_back({m.ref_seq, Eigen::Vector2d(px.x, px.y)});
    }
    auto& obs = tracks_[id];
    obs.push_back({m.cur_seq, Eigen::Vector2d(px_cur.x, px_cur.y)});
    if (obs.size() > static_cast<std::size_t>(o_.track_views))
      obs.erase(obs.begin(), obs.end() - o_.track_views);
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
      if (refine_point(views, view_px, K, std::max(1, tri_.refine_iterations), X, &worst) &&
          worst <= tri_.max_reprojection_px) {
        X_sfm = X;
      } else {
        views.clear();
      }
    }
    if (views.empty()) views = {kf_T_cam_sfm_.at(m.ref_seq), kf_T_cam_sfm_.at(m.cur_seq)};
    const auto D = depth ? depth->point_depth(px.x, px.y) : std::nullopt;
    if (D) {
      double sigma_rel = 0;  // predicted range sigma per px, share of the range
      if (o_.max_range_sigma > 0) {
        const Eigen::Vector3d c_ref = T_sfm_ref.translation();
        std::size_t from = 0;  // the ref keyframe's view
        for (std::size_t j = 0; j < views.size(); ++j)
          if ((views[j].inverse().translation() - c_ref).norm() < 1e-12) from = j;
        sigma_rel = range_sigma_per_px(views, K, X_sfm, from) / (X_sfm - c_ref).norm();
      }
      candidates.push_back({X_sfm, *D, sigma_rel});
    } else {
      out.sfm_only.push_back(X_sfm);
    }
    cloud.points.push_back(X_sfm.cast<float>());
    if (image != nullptr && !image->empty()) {
      const int u = std::clamp(static_cast<int>(std::lround(px.x)), 0, image->cols - 1);
      const int v = std::clamp(static_cast<int>(std::lround(px.y)), 0, image->rows - 1);
      const cv::Vec3b bgr = image->at<cv::Vec3b>(v, u);
      cloud.colors.push_back({bgr[2], bgr[1], bgr[0]});
    }
    prev_z_cur_[match.cur] = (out.T_sfm_cur.inverse() * X_sfm).z();
  }
  // Conditioning gate: tie points whose predicted range sigma exceeds max_range_sigma,
  // but never fewer than the best-conditioned min_tie_share of the pair's candidates.
  double gate = std::numeric_limits<double>::infinity();
  if (o_.max_range_sigma > 0 && !candidates.empty()) {
    std::vector<double> s;
    s.reserve(candidates.size());
    for (const auto& c : candidates) s.push_back(c.sigma_rel);
    const auto k = static_cast<std::size_t>(std::ceil(o_.min_tie_share * static_cast<double>(s.size())));
    const auto at = s.begin() + static_cast<std::ptrdiff_t>(std::clamp<std::size_t>(k, 1, s.size()) - 1);
    std::nth_element(s.begin(), at, s.end());
    gate = std::max(o_.max_range_sigma, *at);
  }
  for (const auto& c : candidates)
    if (c.sigma_rel <= gate) {
      out.sfm.push_back(c.X_sfm);
      out.depth.push_back(c.depth);
    }
  // Keep only the tracks that can continue (seen in this pair's cur keyframe) and the
  // keyframe poses they still refer to.
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (it->second.back().first != m.cur_seq)
      it = tracks_.erase(it);
    else
      ++it;
  }
  track_of_cur_ = std::move(track_of_cur);
  std::uint64_t oldest = m.cur_seq;
  for (const auto& [tid, o] : tracks_) oldest = std::min(oldest, o.front().first);
  for (auto it = kf_T_cam_sfm_.begin(); it != kf_T_cam_sfm_.end();)
    it = it->first < oldest ? kf_T_cam_sfm_.erase(it) : std::next(it);
  have_prev_ = true;
  prev_cur_seq_ = m.cur_seq;
  T_sfm_prev_cur_ = out.T_sfm_cur;
  return result;
}

}  // namespace rgbdflow::colour
