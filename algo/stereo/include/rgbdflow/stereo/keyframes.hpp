// Keyframe policy of dense_stereo: which frames of a posed stream become stereo
// keyframes, and which earlier keyframe each new one is matched against. Plain types,
// no graph/ include; the node keeps one of these (its only state).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include <Eigen/Geometry>

namespace rgbdflow::stereo {

struct KeyframeOptions {
  double keyframe_step_m = 0.3;    ///< a frame this far from the last keyframe becomes one [m]
  double keyframe_angle_deg = 15;  ///< ... or turned this much from it [deg]
  double min_baseline_m = 1.2;     ///< a partner keyframe is at least this far [m]
  double max_baseline_m = 3.0;     ///< ... and at most this far [m]
  double max_angle_deg = 30;       ///< ... and its optical axis within this angle [deg]
  int max_keyframes = 24;          ///< kept keyframes (oldest dropped first)
};

/// Keyframes with their payload (e.g. the frame's colour image) and pose.
template <class Payload>
class KeyframeBuffer {
 public:
  struct Keyframe {
    std::uint64_t id = 0;
    Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
    Payload payload;
  };
  struct Decision {
    bool keyframe = false;            ///< the frame was kept as a keyframe
    std::optional<Keyframe> partner;  ///< the keyframe to match it against (none: see why)
    std::string why;                  ///< why no keyframe or no partner
  };

  explicit KeyframeBuffer(const KeyframeOptions& options = {}) : options_(options) {}

  /// Offers one frame. A keyframe is paired with the most recent earlier keyframe whose
  /// baseline lies in [min_baseline_m, max_baseline_m] and whose optical axis is within
  /// max_angle_deg.
  Decision add(std::uint64_t id, const Eigen::Isometry3d& T_world_camera, Payload payload) {
    Decision d;
    if (!keyframes_.empty()) {
      const Keyframe& last = keyframes_.back();
      const double step = (T_world_camera.translation() - last.T_world_camera.translation()).norm();
      if (step < options_.keyframe_step_m &&
          angle_deg(last.T_world_camera, T_world_camera) < options_.keyframe_angle_deg) {
        d.why = "not a keyframe";
        return d;
      }
    }
    d.keyframe = true;
    for (auto it = keyframes_.rbegin(); it != keyframes_.rend(); ++it) {
      const double b = (T_world_camera.translation() - it->T_world_camera.translation()).norm();
      if (b < options_.min_baseline_m) continue;
      if (b > options_.max_baseline_m) break;  // older ones are farther still (mostly)
      if (angle_deg(it->T_world_camera, T_world_camera) > options_.max_angle_deg) continue;
      d.partner = *it;
      break;
    }
    if (!d.partner) d.why = "no earlier keyframe within the baseline and angle limits";
    keyframes_.push_back({id, T_world_camera, std::move(payload)});
    while (static_cast<int>(keyframes_.size()) > std::max(1, options_.max_keyframes)) keyframes_.pop_front();
    return d;
  }

  [[nodiscard]] std::size_t size() const { return keyframes_.size(); }

  /// Angle between the optical axes (camera z) of two poses [deg].
  static double angle_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    const double c = std::clamp(a.linear().col(2).dot(b.linear().col(2)), -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
  }

 private:
  KeyframeOptions options_;
  std::deque<Keyframe> keyframes_;
};

}  // namespace rgbdflow::stereo
