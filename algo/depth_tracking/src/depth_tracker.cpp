// DepthTracker: frame-to-frame, frame-to-keyframe and frame-to-model depth tracking
// with validated alignments and counted fallbacks.
#include "rgbdflow/depth_tracking/depth_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow::mapping {

const char* track_reference_name(TrackReference r) {
  switch (r) {
    case TrackReference::kFrame:
      return "frame";
    case TrackReference::kKeyframe:
      return "keyframe";
    case TrackReference::kModel:
      return "model";
  }
  return "?";
}

std::vector<std::pair<std::string, TrackReference>> track_reference_names() {
  std::vector<std::pair<std::string, TrackReference>> names;
  for (const auto r : {TrackReference::kFrame, TrackReference::kKeyframe, TrackReference::kModel})
    names.emplace_back(track_reference_name(r), r);
  return names;
}

std::vector<std::pair<std::string, TrackMethod>> track_method_names() {
  return {{"projective", TrackMethod::kProjective}, {"gicp", TrackMethod::kGicp}};
}

Eigen::Matrix<double, 6, 6> move_information(const Eigen::Matrix<double, 6, 6>& information_a,
                                             const Eigen::Isometry3d& T_b_a) {
  // A exp(xi) A^-1 p = p + (R w) x (p - t) + R v: w' = R w, v' = R v + [t]x R w.
  const Eigen::Matrix3d R = T_b_a.linear();
  const Eigen::Vector3d t = T_b_a.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  Eigen::Matrix<double, 6, 6> ad_inv;  // Ad(T_b_a)^-1 = Ad(T_a_b)
  ad_inv.topLeftCorner<3, 3>() = R.transpose();
  ad_inv.topRightCorner<3, 3>().setZero();
  ad_inv.bottomLeftCorner<3, 3>() = -R.transpose() * tx;
  ad_inv.bottomRightCorner<3, 3>() = R.transpose();
  return ad_inv.transpose() * information_a * ad_inv;
}

RelativePose relative_pose(const TrackResult& r, std::uint64_t ref_seq, std::uint64_t cur_seq,
                           std::uint64_t keyframe_seq) {
  RelativePose rel;
  rel.ref_seq = ref_seq;
  rel.cur_seq = cur_seq;
  if (r.source == TrackSource::kFirst) {
    rel.valid = false;
    rel.status = "first frame";
    return rel;
  }
  rel.T_ref_cur = r.T_prev_cur;
  rel.valid = r.valid;
  rel.status = r.valid ? "ok" : r.status;
  rel.inliers = r.icp.inliers;
  rel.residual = r.icp.rms_m;
  rel.information = r.information_prev_cur;
  if (r.valid && r.source == TrackSource::kKeyframe && keyframe_seq != ref_seq)
    rel.measured_from_seq = keyframe_seq;
  return rel;
}

const char* track_source_name(TrackSource s) {
  switch (s) {
    case TrackSource::kFirst:
      return "first";
    case TrackSource::kModel:
      return "model";
    case TrackSource::kKeyframe:
      return "keyframe";
    case TrackSource::kFrame:
      return "frame";
    case TrackSource::kFallbackFrame:
      return "fallback frame-to-frame";
    case TrackSource::kFallbackVelocity:
      return "fallback constant velocity";
  }
  return "?";
}

std::string TrackerCounts::summary() const {
  std::ostringstream s;
  s << "frames " << frames << ": model " << model << ", keyframe " << keyframe << ", frame " << frame
    << ", fallback frame-to-frame " << fallback_frame << ", fallback constant velocity " << fallback_velocity
    << " (rejected: model coverage " << model_low_coverage << ", icp status " << rejected_icp
    << ", inlier share " << rejected_inliers << ", rms " << rejected_rms << ", jump " << rejected_jump
    << "), keyframes " << keyframes;
  return s.str();
}

namespace {

Eigen::Isometry3d orthonormal(Eigen::Isometry3d T) {
  // Keep chained poses on SO(3): Isometry3d::inverse() assumes it.
  T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return T;
}

std::string fmt(double v, int prec = 4) {
  std::ostringstream s;
  s.precision(prec);
  s << v;
  return s.str();
}

}  // namespace

#ifndef RGBDFLOW_HAVE_PCL
AlignFn gicp_align(const PclRegistrationOptions&) {
  throw std::invalid_argument("method gicp needs PCL, which this build was configured without");
}
#endif

DepthTracker::DepthTracker(const TrackerOptions& options)
    : opt_(options),
      max_correction_rad_(opt_.max_correction_deg * M_PI / 180.0),
      keyframe_rotation_rad_(opt_.keyframe_rotation_deg * M_PI / 180.0) {
  if (opt_.method == TrackMethod::kGicp) {
    if (opt_.reference == TrackReference::kModel)
      throw std::invalid_argument("method gicp works with reference frame or keyframe, not model");
    opt_.icp.levels = 1;  // GICP uses the full-resolution vertices only
    if (!opt_.align) opt_.align = gicp_align(opt_.gicp);
    // GICP's fitness is a mean squared point distance, not a point-to-plane RMS.
    opt_.max_rms_m = std::max(opt_.max_rms_m, opt_.gicp.max_correspondence_m);
  }
  if (opt_.reference == TrackReference::kModel) {
    if (opt_.model_level < 0 || opt_.model_level >= opt_.icp.levels)
      throw std::invalid_argument("model_level must be in [0, levels - 1]");
    if (opt_.align && opt_.model_level != 0)
      throw std::invalid_argument("a replaced alignment (align) works with model_level 0 only");
    vdb::TsdfOptions t;
    t.voxel_m = opt_.model_voxel_m;
    t.truncation_m = opt_.model_truncation_m;
    t.depth_min_m = opt_.icp.min_depth_m;
    t.depth_max_m = opt_.model_depth_max_m;
    t.max_weight = opt_.model_max_weight;
    t.color = false;
    // Constant observation weight (KinectFusion): the linear fall-off behind the surface
    // weights noisy samples by their sign and moves the zero crossing with the noise level.
    t.weight_falloff = false;
    model_ = std::make_unique<vdb::TsdfVolume>(t);
  }
}

DepthTracker::~DepthTracker() = default;

std::string DepthTracker::summary() const {
  return "tracking summary (reference " + std::string(track_reference_name(opt_.reference)) +
         "): " + counts_.summary();
}

IcpResult DepthTracker::align(const DepthPyramid& cur, const DepthPyramid& ref,
                              const Eigen::Isometry3d& guess, int source_offset) const {
  return opt_.align ? opt_.align(cur, ref, guess)
                    : align_projective(cur, ref, guess, opt_.icp, source_offset);
}

std::string DepthTracker::validate(const IcpResult& r, const Eigen::Isometry3d& T_guess) {
  if (!r.valid) {
    ++counts_.rejected_icp;
    return r.status;
  }
  if (r.inlier_share < opt_.min_inlier_share) {
    ++counts_.rejected_inliers;
    return "inlier share " + fmt(r.inlier_share, 3) + " < " + fmt(opt_.min_inlier_share, 3);
  }
  if (r.rms_m > opt_.max_rms_m) {
    ++counts_.rejected_rms;
    return "rms residual " + fmt(r.rms_m * 1e3, 3) + " mm > " + fmt(opt_.max_rms_m * 1e3, 3) + " mm";
  }
  const Eigen::Isometry3d corr = T_guess.inverse() * r.T_ref_cur;
  const double dt = corr.translation().norm();
  const double da = Eigen::AngleAxisd(corr.linear()).angle();
  if (dt > opt_.max_correction_m || da > max_correction_rad_) {
    ++counts_.rejected_jump;
    return "jump from the prediction " + fmt(dt * 1e3, 3) + " mm / " + fmt(da * 180 / M_PI, 3) + " deg";
  }
  return {};
}

void DepthTracker::fuse(const cv::Mat& depth_m, const PinholeCamera& k, const Eigen::Isometry3d& T) {
  vdb::DepthObservation obs;
  obs.depth = depth_m;
  obs.depth_camera = k;
  obs.T_world_camera = T;
  model_->integrate(obs);
}

TrackResult DepthTracker::track(const cv::Mat& depth_m, const PinholeCamera& k,
                                const Eigen::Isometry3d& T_world_first) {
  build_pyramid(depth_m, k, opt_.icp, cur_);  // reuses the buffers of a previous frame
  ++counts_.frames;
  TrackResult res;
  if (!started_) {
    started_ = true;
    res.T_world_camera = orthonormal(T_world_first);
    res.valid = true;
    res.source = TrackSource::kFirst;
    res.status = "first frame";
    T_world_prev_ = T_world_key_ = res.T_world_camera;
    if (model_) {
      fuse(depth_m, k, res.T_world_camera);
      res.fused = true;
    }
    if (opt_.reference == TrackReference::kKeyframe) {
      key_ = cur_;
      ++counts_.keyframes;
      res.new_keyframe = true;
    }
    std::swap(prev_, cur_);
    return res;
  }

  const Eigen::Isometry3d vel = opt_.constant_velocity ? velocity_ : Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d predicted = orthonormal(T_world_prev_ * vel);
  std::string why;  // reasons of rejected alignments, in order
  bool accepted = false;

  if (opt_.reference == TrackReference::kModel) {
    // The model seen from the prediction at the pyramid level the alignment ends on.
    const int L = opt_.model_level;
    const auto uL = static_cast<std::size_t>(L);
    const PinholeCamera& kl = cur_.levels[uL].camera;
    vdb::RaycastOptions ro;
    ro.min_depth_m = opt_.icp.min_depth_m;
    ro.max_depth_m = opt_.model_depth_max_m;
    // Rays are searched around the frame's own depth: the model surface it is aligned
    // to is there up to the motion error (max_correction_m) and the truncation band.
    ro.start_hint = cur_.depth[uL];
    ro.hint_margin_m = opt_.max_correction_m + 2 * opt_.model_truncation_m;
    ro.hinted_only = true;
    const auto t0 = std::chrono::steady_clock::now();
    const vdb::RaycastResult view = model_->raycast(predicted, kl, ro);
    res.raycast_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    IcpOptions vo = opt_.icp;
    vo.levels = opt_.icp.levels - L;
    build_pyramid(view.depth, kl, vo, model_view_);
    // The finest model level takes the ray-cast normals (TSDF gradient: smoother than
    // differences of the ray-cast depth).
    DepthLevel& l0 = model_view_.levels[0];
    l0.valid = 0;
    for (int v = 0; v < kl.height; ++v) {
      const cv::Vec3f* n = view.normals.ptr<cv::Vec3f>(v);
      for (int u = 0; u < kl.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * kl.width + u;
        if (!(l0.vertices[i].z() > 0) || !(n[u][0] == n[u][0])) {
          l0.normals[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
          continue;
        }
        l0.normals[i] = Eigen::Vector3f(n[u][0], n[u][1], n[u][2]);
        ++l0.valid;
      }
    }
    const double coverage =
        cur_.levels[uL].valid > 0 ? static_cast<double>(view.hit_pixels) / cur_.levels[uL].valid : 0.0;
    if (coverage < opt_.model_min_coverage) {
      ++counts_.model_low_coverage;
      why = "model: ray-cast covers " + fmt(coverage * 100, 3) + " % of the frame";
    } else {
      res.icp = align(cur_, model_view_, Eigen::Isometry3d::Identity(), L);
      const std::string reason = validate(res.icp, Eigen::Isometry3d::Identity());
      if (reason.empty()) {
        res.T_world_camera = orthonormal(predicted * res.icp.T_ref_cur);
        res.source = TrackSource::kModel;
        ++counts_.model;
        accepted = true;
      } else {
        why = "model: " + reason;
      }
    }
  } else if (opt_.reference == TrackReference::kKeyframe) {
    const Eigen::Isometry3d guess = T_world_key_.inverse() * predicted;
    res.icp = align(cur_, key_, guess);
    const std::string reason = validate(res.icp, guess);
    if (reason.empty()) {
      res.T_world_camera = orthonormal(T_world_key_ * res.icp.T_ref_cur);
      res.source = TrackSource::kKeyframe;
      ++counts_.keyframe;
      accepted = true;
    } else {
      why = "keyframe: " + reason;
    }
  }

  const bool try_frame = opt_.reference == TrackReference::kFrame || opt_.fallback_to_frame;
  if (!accepted && try_frame) {
    const IcpResult r = align(cur_, prev_, vel);
    const std::string reason = validate(r, vel);
    if (reason.empty()) {
      res.icp = r;
      res.T_world_camera = orthonormal(T_world_prev_ * r.T_ref_cur);
      if (opt_.reference == TrackReference::kFrame) {
        res.source = TrackSource::kFrame;
        ++counts_.frame;
      } else {
        res.source = TrackSource::kFallbackFrame;
        ++counts_.fallback_frame;
      }
      accepted = true;
    } else {
      why += (why.empty() ? "" : "; ") + std::string("frame-to-frame: ") + reason;
      if (res.icp.iterations == 0) res.icp = r;
    }
  }
  if (!accepted) {
    res.T_world_camera = predicted;
    res.source = TrackSource::kFallbackVelocity;
    ++counts_.fallback_velocity;
  }
  res.valid = accepted;
  res.status = why.empty() ? "ok"
                           : why + (accepted ? std::string(" -> ") + track_source_name(res.source)
                                             : std::string(" -> pose predicted (constant velocity)"));
  res.T_prev_cur = orthonormal(T_world_prev_.inverse() * res.T_world_camera);
  if (accepted) {
    // The alignment's reference frame: the prediction (model), the keyframe, the previous frame.
    const Eigen::Isometry3d T_world_ref = res.source == TrackSource::kModel      ? predicted
                                          : res.source == TrackSource::kKeyframe ? T_world_key_
                                                                                 : T_world_prev_;
    res.information_prev_cur = move_information(res.icp.information, T_world_prev_.inverse() * T_world_ref);
  }
  // The prediction keeps its velocity (constant-velocity motion model).
  velocity_ = accepted || opt_.constant_velocity ? res.T_prev_cur : Eigen::Isometry3d::Identity();
  T_world_prev_ = res.T_world_camera;

  if (model_ && accepted) {
    const auto t0 = std::chrono::steady_clock::now();
    fuse(depth_m, k, res.T_world_camera);
    res.fuse_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    res.fused = true;
  }
  if (opt_.reference == TrackReference::kKeyframe) {
    const Eigen::Isometry3d T_key_cur = T_world_key_.inverse() * res.T_world_camera;
    const bool new_kf = !accepted || res.source != TrackSource::kKeyframe ||
                        T_key_cur.translation().norm() > opt_.keyframe_translation_m ||
                        Eigen::AngleAxisd(T_key_cur.linear()).angle() > keyframe_rotation_rad_ ||
                        res.icp.inlier_share < opt_.keyframe_min_inlier_share;
    if (new_kf) {
      key_ = cur_;
      T_world_key_ = res.T_world_camera;
      ++counts_.keyframes;
      res.new_keyframe = true;
    }
  }
  std::swap(prev_, cur_);
  return res;
}

}  // namespace rgbdflow::mapping
