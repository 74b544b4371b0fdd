// Ray-cast RGB-D frames of the plane scene along a short arc with known motion, and
// the inputs each colour-motion stage gets from the one before, computed with the
// algorithm libraries (features, sfm): for the node tests of sift, matcher, five_point
// and triangulation, and the colour_motion integration tests.
#pragma once

#include <cmath>
#include <memory>
#include <vector>

#include "rgbdflow/features/keyframe_matcher.hpp"
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/sfm/testing/plane_scene.hpp"

namespace rgbdflow::colour::testing {

inline Eigen::Isometry3d T_color_depth_test() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.025, 0.0, 0.0);  // Kinect-like 2.5 cm baseline
  return T;
}

/// Depth camera -> world along a short arc: 2 cm / frame sideways, 0.25 deg yaw / frame.
inline Eigen::Isometry3d T_world_depth(int i, bool translate = true) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.25 * i * M_PI / 180, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.1 * i * M_PI / 180, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  if (translate) T.translation() = Eigen::Vector3d(0.02 * i, 0.004 * i, 0.01 * i);
  return T;
}

/// Truth: colour-camera motion T_ref_cur between frames a and b.
inline Eigen::Isometry3d colour_truth(const std::vector<RgbdFrame>& f, std::size_t a, std::size_t b) {
  const Eigen::Isometry3d& Tcd = f[a].T_color_depth;
  return Tcd * f[a].T_world_camera_gt->inverse() * *f[b].T_world_camera_gt * Tcd.inverse();
}

inline std::vector<RgbdFrame> render(int n, bool translate = true, bool textured = true) {
  static const PlaneScene scene;
  std::vector<RgbdFrame> out;
  for (int i = 0; i < n; ++i)
    out.push_back(scene.render(T_world_depth(i, translate), static_cast<std::uint64_t>(i),
                               T_color_depth_test(), textured));
  return out;
}

/// What the sift node emits for each frame (default options).
inline std::vector<std::shared_ptr<const Features>> features_of(const std::vector<RgbdFrame>& frames) {
  const SiftDetector sift({});
  std::vector<std::shared_ptr<const Features>> out;
  for (const auto& frame : frames) {
    auto f = std::make_shared<Features>();
    SiftResult r = sift.detect(frame.color);
    f->keypoints = std::move(r.keypoints);
    f->descriptors = r.descriptors;
    f->image_width = frame.color.cols;
    f->image_height = frame.color.rows;
    f->camera = frame.color_camera;
    f->seq = frame.index;
    f->frame = std::make_shared<const RgbdFrame>(frame);
    out.push_back(f);
  }
  return out;
}

/// What the matcher node emits with keyframe_max_gap = max_gap, keyframe_share = 0.05.
inline std::vector<std::shared_ptr<const Matches>> matches_of(
    const std::vector<std::shared_ptr<const Features>>& features, int max_gap) {
  KeyframeOptions k;
  k.max_gap = max_gap;
  k.min_tracked_share = 0.05;
  KeyframeMatcher matcher({}, k);
  std::vector<std::shared_ptr<const Matches>> out;
  for (const auto& f : features) out.push_back(std::make_shared<const Matches>(matcher.add(f)));
  return out;
}

}  // namespace rgbdflow::colour::testing
