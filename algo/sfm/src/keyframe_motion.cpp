// Depth-aided rejection + five-point estimate of a keyframe pair; prior chaining.
#include "rgbdflow/sfm/keyframe_motion.hpp"

#include <string>

namespace rgbdflow::colour {

void matched_pixels(const Matches& m, std::vector<cv::Point2d>& ref_px, std::vector<cv::Point2d>& cur_px) {
  ref_px.clear();
  cur_px.clear();
  ref_px.reserve(m.matches.size());
  cur_px.reserve(m.matches.size());
  for (const auto& x : m.matches) {
    const cv::Point2f a = m.ref->keypoints[static_cast<std::size_t>(x.ref)].pt;
    const cv::Point2f b = m.cur->keypoints[static_cast<std::size_t>(x.cur)].pt;
    ref_px.emplace_back(a.x, a.y);
    cur_px.emplace_back(b.x, b.y);
  }
}

namespace {

void estimate(const Matches& m, const std::optional<Eigen::Isometry3d>& prior_depth,
              const FivePointOptions& fp, const KeyframeMotionOptions& o, const DepthLookupOptions& dl,
              RelativePose& pose, Matches& inliers) {
  std::vector<cv::Point2d> ref_px, cur_px;
  matched_pixels(m, ref_px, cur_px);
  const Eigen::Matrix3d K = m.cur->camera.K();
  // Depth-aided rejection before RANSAC.
  std::vector<int> kept(ref_px.size());
  for (std::size_t i = 0; i < kept.size(); ++i) kept[i] = static_cast<int>(i);
  std::string note;
  const RgbdFrame* ref_frame = m.ref->frame.get();
  if (prior_depth && o.prior_threshold_px > 0 && ref_frame != nullptr) {
    if (auto depth = colour_depth(ref_frame, dl)) {
      const Eigen::Isometry3d& T_cd = ref_frame->T_color_depth;
      const Eigen::Isometry3d T_cur_ref = (T_cd * *prior_depth * T_cd.inverse()).inverse();
      std::vector<std::optional<Eigen::Vector3d>> X(ref_px.size());
      for (std::size_t i = 0; i < X.size(); ++i) X[i] = depth->point_colour(ref_px[i].x, ref_px[i].y);
      const auto rej = reject_by_prior(X, cur_px, T_cur_ref, K, o.prior_threshold_px);
      std::vector<cv::Point2d> r2, c2;
      kept.clear();
      for (std::size_t i = 0; i < X.size(); ++i) {
        if (!rej.keep[i]) continue;
        kept.push_back(static_cast<int>(i));
        r2.push_back(ref_px[i]);
        c2.push_back(cur_px[i]);
      }
      ref_px.swap(r2);
      cur_px.swap(c2);
      note = "; prior rejected " + std::to_string(rej.rejected) + " of " + std::to_string(rej.checked);
    }
  }
  const FivePointResult r = estimate_five_point(ref_px, cur_px, K, fp);
  pose.T_ref_cur = r.T_ref_cur;
  pose.inliers = r.inliers;
  pose.residual = r.residual_px;
  pose.valid = r.valid;
  pose.status = r.status + note;
  if (!r.valid) return;
  for (std::size_t k = 0; k < kept.size(); ++k)
    if (r.inlier_mask[k]) inliers.matches.push_back(m.matches[static_cast<std::size_t>(kept[k])]);
  inliers.valid = true;
}

}  // namespace

KeyframeMotion estimate_keyframe_motion(const Matches& m, const std::optional<Eigen::Isometry3d>& prior,
                                        const FivePointOptions& fp, const KeyframeMotionOptions& o,
                                        const DepthLookupOptions& dl) {
  KeyframeMotion out;
  RelativePose& pose = out.pose;
  pose.ref_seq = m.ref_seq;
  pose.cur_seq = m.cur_seq;
  pose.up_to_scale = true;
  pose.valid = false;
  Matches& inliers = out.inliers;  // the header fields of m, without copying its matches
  inliers.ref_seq = m.ref_seq;
  inliers.cur_seq = m.cur_seq;
  inliers.ref = m.ref;
  inliers.cur = m.cur;
  inliers.keyframe = m.keyframe;
  inliers.candidates = m.candidates;
  inliers.after_ratio = m.after_ratio;
  inliers.after_mutual = m.after_mutual;
  inliers.tracked_share = m.tracked_share;
  inliers.valid = false;
  if (!m.valid) {
    pose.status = m.status;
  } else if (!m.keyframe) {
    pose.status = "not a keyframe";
  } else {
    estimate(m, prior, fp, o, dl, pose, inliers);
  }
  if (!inliers.valid) inliers.status = pose.status;
  return out;
}

std::optional<Eigen::Isometry3d> PriorChain::add(const Matches& m, const RelativePose* p) {
  std::optional<Eigen::Isometry3d> T;
  if (p != nullptr && p->valid && !p->up_to_scale) {
    if (p->ref_seq == m.ref_seq && p->cur_seq == m.cur_seq) {
      T = p->T_ref_cur;
    } else if (ok_ && ref_seq_ == m.ref_seq && p->ref_seq == last_seq_ && p->cur_seq == m.cur_seq) {
      T = T_ref_last_ * p->T_ref_cur;
    }
  }
  ok_ = T.has_value();
  if (T) {
    T_ref_last_ = *T;
    ref_seq_ = m.ref_seq;
    last_seq_ = m.cur_seq;
  }
  if (m.keyframe) {  // the chain restarts at the new keyframe
    T_ref_last_ = Eigen::Isometry3d::Identity();
    ref_seq_ = last_seq_ = m.cur_seq;
    ok_ = true;
  }
  return T;
}

}  // namespace rgbdflow::colour
