// The keyframe gate: the keyframe's Shi-Tomasi corners tracked by pyramidal KLT frame to
// frame, and the predicted overlap of its depth samples under the accumulated depth motion.
#include "rgbdflow/features/keyframe_gate.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace rgbdflow::colour {

double predicted_overlap(const std::vector<Eigen::Vector3d>& points_kf, const Eigen::Isometry3d& T_cur_kf,
                         const PinholeCamera& color_camera, const Eigen::Isometry3d& T_color_depth) {
  if (points_kf.empty()) return 0.0;
  const Eigen::Isometry3d T_color_kf = T_color_depth * T_cur_kf;
  std::size_t seen = 0;
  for (const auto& p : points_kf) {
    const Eigen::Vector3d q = T_color_kf * p;
    if (q.z() <= 1e-6) continue;
    const Eigen::Vector2d uv = color_camera.project(q);
    // Pixel centres at integers: the image spans [-0.5, w - 0.5).
    if (uv.x() >= -0.5 && uv.x() < color_camera.width - 0.5 && uv.y() >= -0.5 &&
        uv.y() < color_camera.height - 0.5)
      ++seen;
  }
  return static_cast<double>(seen) / static_cast<double>(points_kf.size());
}

std::vector<Eigen::Vector3d> depth_samples(const RgbdFrame& frame, int step_px, double max_depth_m) {
  std::vector<Eigen::Vector3d> out;
  if (frame.depth.empty() || frame.depth.type() != CV_32FC1 || step_px < 1) return out;
  const auto& cam = frame.depth_camera;
  for (int v = step_px / 2; v < frame.depth.rows; v += step_px) {
    const auto* row = frame.depth.ptr<float>(v);
    for (int u = step_px / 2; u < frame.depth.cols; u += step_px) {
      const double z = row[u];
      if (!(z > 0.0) || !std::isfinite(z) || (max_depth_m > 0.0 && z > max_depth_m)) continue;
      out.push_back(cam.back_project(u, v, z));
    }
  }
  return out;
}

KeyframeGate::KeyframeGate(const KeyframeGateOptions& o) : o_(o) {
  if (!(o.min_overlap >= 0.0 && o.min_overlap <= 1.0))
    throw std::invalid_argument("KeyframeGate: min_overlap must be in [0, 1]");
  if (!(o.min_tracked_share >= 0.0 && o.min_tracked_share <= 1.0))
    throw std::invalid_argument("KeyframeGate: min_tracked_share must be in [0, 1]");
  if (o.max_corners < 1 || o.klt_window_px < 3 || o.klt_levels < 1 || !(o.corner_quality > 0.0) ||
      o.min_corner_distance_px < 0.0)
    throw std::invalid_argument(
        "KeyframeGate: max_corners >= 1, klt_window_px >= 3, klt_levels >= 1, corner_quality > 0, "
        "min_corner_distance_px >= 0");
  if (o.min_gap < 1 || o.max_gap < 0 || o.sample_step_px < 1 || o.max_depth_m < 0.0)
    throw std::invalid_argument(
        "KeyframeGate: min_gap >= 1, max_gap >= 0, sample_step_px >= 1, max_depth_m >= 0");
}

namespace {

cv::Mat grey_of(const cv::Mat& color) {
  cv::Mat grey;
  if (color.type() == CV_8UC3) {
    cv::cvtColor(color, grey, cv::COLOR_BGR2GRAY);
  } else if (color.type() == CV_8UC1) {
    grey = color;
  }
  return grey;  // empty: no colour to track
}

}  // namespace

double KeyframeGate::track(const cv::Mat& grey) {
  if (keyframe_corners_ == 0) return 1.0;  // nothing to track: the gap decides
  if (!corners_.empty() && !grey.empty() && grey.size() == prev_grey_.size()) {
    std::vector<cv::Point2f> next;
    std::vector<unsigned char> status;
    std::vector<float> error;
    const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
    cv::calcOpticalFlowPyrLK(prev_grey_, grey, corners_, next, status, error,
                             cv::Size(o_.klt_window_px, o_.klt_window_px), o_.klt_levels - 1, stop);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < next.size(); ++i) {
      const auto& p = next[i];
      if (status[i] == 0 || p.x < 0 || p.y < 0 || p.x > grey.cols - 1 || p.y > grey.rows - 1) continue;
      corners_[kept++] = p;
    }
    corners_.resize(kept);
  } else {
    corners_.clear();  // the colour disappeared or changed size: nothing is tracked any more
  }
  prev_grey_ = grey;
  return static_cast<double>(corners_.size()) / static_cast<double>(keyframe_corners_);
}

void KeyframeGate::make_keyframe(const RgbdFrame& frame, const cv::Mat& grey, std::uint64_t seq) {
  have_keyframe_ = true;
  keyframe_seq_ = seq;
  if (o_.min_overlap > 0.0) points_kf_ = depth_samples(frame, o_.sample_step_px, o_.max_depth_m);
  corners_.clear();
  prev_grey_ = grey;
  if (o_.min_tracked_share > 0.0 && !grey.empty())
    cv::goodFeaturesToTrack(grey, corners_, o_.max_corners, o_.corner_quality, o_.min_corner_distance_px);
  keyframe_corners_ = corners_.size();
  T_kf_cur_.setIdentity();
  ++keyframes_;
}

DetectDecision KeyframeGate::add(std::uint64_t seq, const RgbdFrame& frame, const RelativePose* relative) {
  DetectDecision d;
  d.seq = seq;
  const cv::Mat grey = o_.min_tracked_share > 0.0 ? grey_of(frame.color) : cv::Mat();
  if (!have_keyframe_) {
    d.detect = true;
    d.reason = "first frame";
    make_keyframe(frame, grey, seq);
    return d;
  }
  d.gap = static_cast<int>(seq - keyframe_seq_);
  if (o_.min_tracked_share > 0.0) d.tracked_share = track(grey);
  const bool use_motion = o_.min_overlap > 0.0;
  const bool motion_known = relative != nullptr && relative->valid && !relative->up_to_scale;
  if (use_motion && !motion_known) {
    ++invalid_motions_;
  } else if (use_motion) {
    T_kf_cur_ = T_kf_cur_ * relative->T_ref_cur;  // T_kf_cur = T_kf_prev * T_prev_cur
    d.overlap = predicted_overlap(points_kf_, T_kf_cur_.inverse(), frame.color_camera, frame.T_color_depth);
  }
  if (d.gap < o_.min_gap) return d;
  char buf[96];
  if (use_motion && !motion_known && o_.detect_on_invalid) {
    d.reason = "depth motion not known";
  } else if (d.tracked_share < o_.min_tracked_share) {
    std::snprintf(buf, sizeof buf, "tracked share %.3f < %.3f", d.tracked_share, o_.min_tracked_share);
    d.reason = buf;
  } else if (use_motion && d.overlap < o_.min_overlap) {
    std::snprintf(buf, sizeof buf, "overlap %.3f < %.3f", d.overlap, o_.min_overlap);
    d.reason = buf;
  } else if (o_.max_gap > 0 && d.gap >= o_.max_gap) {
    std::snprintf(buf, sizeof buf, "gap %d frames >= %d", d.gap, o_.max_gap);
    d.reason = buf;
  }
  d.detect = !d.reason.empty();
  if (d.detect) make_keyframe(frame, grey, seq);
  return d;
}

}  // namespace rgbdflow::colour
