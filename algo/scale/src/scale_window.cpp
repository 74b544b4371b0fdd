// Accumulation of keyframe pairs per SFM chain and the scale over the window.
#include "rgbdflow/scale/scale_window.hpp"

namespace rgbdflow::mapping {

std::optional<ScaleWindowResult> ScaleWindow::add(const TiePoints& ties, std::string* why) {
  if (ties.sfm_frame != chain_) {  // a new SFM chain: scales are unrelated
    chain_ = ties.sfm_frame;
    batches_.clear();
    T_sfm_.clear();
    T_sfm_[ties.ref_seq] = Eigen::Isometry3d::Identity();  // the chain's origin keyframe
  }
  T_sfm_[ties.cur_seq] = ties.T_sfm_cur;
  const auto ref = T_sfm_.find(ties.ref_seq);
  if (ref == T_sfm_.end()) {
    if (why != nullptr)
      *why = "keyframe " + std::to_string(ties.ref_seq) + " has no SFM pose in chain " + chain_;
    return std::nullopt;
  }
  batches_.push_back({ties.sfm, ties.depth, ref->second});
  while (window_.window > 0 && batches_.size() > static_cast<std::size_t>(window_.window))
    batches_.pop_front();
  return estimate(ties);
}

ScaleWindowResult ScaleWindow::estimate(const TiePoints& ties) const {
  std::vector<Eigen::Vector3d> sfm, depth;
  std::vector<int> groups;
  for (std::size_t b = 0; b < batches_.size(); ++b) {
    sfm.insert(sfm.end(), batches_[b].sfm.begin(), batches_[b].sfm.end());
    depth.insert(depth.end(), batches_[b].depth.begin(), batches_[b].depth.end());
    groups.insert(groups.end(), batches_[b].sfm.size(), static_cast<int>(b));
  }
  const PautaResult r = estimate_scale(sfm, depth, pauta_, &groups);
  ScaleWindowResult out;
  ScaleEstimate& s = out.scale;
  s.scale = r.scale;
  s.scale_xyz = r.scale_xyz;
  s.per_axis = pauta_.per_axis;
  s.valid = r.valid;
  s.status = r.status + " (" + std::to_string(r.points_kept) + " of " + std::to_string(r.points_in) +
             " tie points over " + std::to_string(batches_.size()) + " pairs)";
  s.ratios_used = r.isotropic.ratios;
  s.inliers = r.isotropic.inliers;
  s.sigma = r.isotropic.sigma;
  s.iterations = r.isotropic.iterations;
  // Depth points into the chain's metric frame: the ref keyframe's SFM pose with its
  // translation scaled to metres, after the depth-to-colour extrinsics.
  TiePoints& w = out.tie_points;
  w.sfm_frame = chain_;
  w.depth_frame = "sfm_metric";
  w.ref_seq = ties.ref_seq;
  w.cur_seq = ties.cur_seq;
  w.T_sfm_cur = ties.T_sfm_cur;
  w.sfm = std::move(sfm);
  w.depth.reserve(depth.size());
  const double scale = r.valid ? r.scale : 1.0;
  for (const auto& b : batches_) {
    Eigen::Isometry3d T = b.T_sfm_ref;
    T.translation() *= scale;
    const Eigen::Isometry3d T_metric_depth = T * T_color_depth_;
    for (const auto& d : b.depth) w.depth.push_back(T_metric_depth * d);
  }
  return out;
}

}  // namespace rgbdflow::mapping
