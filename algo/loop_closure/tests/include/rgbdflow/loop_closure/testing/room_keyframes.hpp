// Keyframes of the synthetic room (rgbdflow_synthetic: Kinect-like depth noise and
// quantisation, procedural textures) as the sift node emits them, at chosen poses: a
// revisit and a view elsewhere with the same materials. For the loop_closure algorithm
// and node tests.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/synthetic/scene.hpp"
#include "rgbdflow/types/features.hpp"

namespace rgbdflow::loop::testing {

// What the sift node emits for the frame rendered with the depth camera at T_world_depth.
inline Features keyframe(const Eigen::Isometry3d& T_world_depth, std::uint64_t seq) {
  static const synth::Sequence room({synth::SceneKind::kRoom});
  static synth::Renderer renderer(synth::default_sensor(synth::SceneKind::kRoom));
  static const colour::SiftDetector sift({});
  const synth::RenderedFrame r = renderer.render(room.static_scene(), T_world_depth, seq);
  auto frame = std::make_shared<RgbdFrame>();
  frame->color = r.color;
  frame->depth = r.depth;
  frame->color_camera = renderer.options().color_camera;
  frame->depth_camera = renderer.options().depth_camera;
  frame->T_color_depth = renderer.options().T_color_depth;
  frame->index = seq;
  colour::SiftResult d = sift.detect(frame->color);
  Features f;
  f.keypoints = std::move(d.keypoints);
  f.descriptors = d.descriptors;
  f.image_width = frame->color.cols;
  f.image_height = frame->color.rows;
  f.camera = frame->color_camera;
  f.seq = seq;
  f.frame = std::move(frame);
  return f;
}

// Keyframe 0 looks across the table from one long side; keyframes 30 and 60 look at the
// opposite wall and along the room; keyframe 100 revisits 0 from 15 cm away, turned by
// about 8 deg.
struct RoomVisits {
  std::vector<std::pair<std::uint64_t, Eigen::Isometry3d>> poses = {
      {0, look_at({-0.5, -2.0, 1.5}, {-0.4, 0.3, 0.75})},
      {30, look_at({0.5, 2.0, 1.5}, {0.8, -0.3, 0.75})},
      {60, look_at({-2.8, 0.0, 1.5}, {0.0, 0.2, 0.8})},
      {100, look_at({-0.4, -1.92, 1.58}, {-0.05, 0.3, 0.8})},
  };
  /// The end wall of the room: the same materials, no surface in common with 0 or 30.
  Eigen::Isometry3d elsewhere = look_at({1.8, -0.2, 1.5}, {3.5, 0.4, 1.0});
};

}  // namespace rgbdflow::loop::testing
