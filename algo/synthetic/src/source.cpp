// The synthetic_rgbd frame source: options resolved against the scene's defaults,
// frames assembled with their ground truth.
#include "rgbdflow/synthetic/source.hpp"

#include <algorithm>

namespace rgbdflow::synth {
namespace {

PinholeCamera sized(const PinholeCamera& c, int width, int height) {
  if (width <= 0 && height <= 0) return c;
  return c.scaled(width > 0 ? width : c.width, height > 0 ? height : c.height);
}

}  // namespace

SequenceOptions sequence_options(const SourceOptions& o) {
  SequenceOptions so;
  so.kind = o.scene;
  so.frames = o.path_frames == -1 ? o.frames : o.path_frames == 0 ? -1 : o.path_frames;
  so.seed = static_cast<std::uint64_t>(o.seed);
  so.camera_height_m = o.camera_height_m;
  so.box_empty_frames = o.box_empty_frames;
  so.box_move_frames = o.box_move_frames;
  so.box_still_frames = o.box_still_frames;
  so.box_mixed = o.box_mode == BoxMode::kMixed;
  return so;
}

SensorOptions sensor_options(const SourceOptions& o) {
  SensorOptions s = default_sensor(o.scene);
  s.depth_camera = sized(s.depth_camera, o.width, o.height);
  s.color_camera = sized(s.color_camera, o.color_width, o.color_height);
  if (o.baseline_m >= 0) s.T_color_depth.translation() = Eigen::Vector3d(-o.baseline_m, 0, 0);
  s.depth_min_m = o.depth_min_m;
  s.depth_max_m = o.depth_max_m;
  if (o.noise_c0_m >= 0) s.noise_c0_m = o.noise_c0_m;
  if (o.noise_c2 >= 0) s.noise_c2 = o.noise_c2;
  if (o.noise_z0_m >= 0) s.noise_z0_m = o.noise_z0_m;
  switch (o.quantisation) {
    case QuantisationChoice::kSceneDefault:
      break;
    case QuantisationChoice::kNone:
      s.quantisation = Quantisation::kNone;
      break;
    case QuantisationChoice::kStep:
      s.quantisation = Quantisation::kStep;
      break;
    case QuantisationChoice::kDisparity:
      s.quantisation = Quantisation::kDisparity;
      break;
  }
  s.quant_step_m = o.quant_step_m;
  s.disparity_step_px = o.disparity_step_px;
  s.stereo_baseline_m = o.stereo_baseline_m;
  s.grazing_deg = o.grazing_deg;
  s.dropout_share = o.dropout_share;
  s.blur_share = o.blur_share;
  s.blur_px = o.blur_px;
  s.noisy_share = o.noisy_share;
  s.noisy_scale = o.noisy_scale;
  s.exposure_share = o.exposure_share;
  s.exposure_gain_min = o.exposure_gain_min;
  s.exposure_gain_max = o.exposure_gain_max;
  s.seed = static_cast<std::uint64_t>(o.seed);
  s.threads = o.threads;
  return s;
}

const char* box_event_name(BoxEvent e) {
  static constexpr const char* kNames[] = {"single", "pair", "border", "non_box"};  // by enumerator
  return kNames[static_cast<int>(e)];
}

Source::Source(const SourceOptions& o)
    : sequence_(sequence_options(o)),
      renderer_(sensor_options(o)),
      frames_(o.frames < 0 ? sequence_.frames() : std::min(o.frames, sequence_.frames())),
      fps_(o.fps),
      name_(std::string("synthetic:") + scene_kind_name(o.scene)) {}

SourceFrame Source::render(int i) {
  const Eigen::Isometry3d T_world_camera = sequence_.T_world_camera(i);
  RenderedFrame r = renderer_.render(sequence_.scene_at(i), T_world_camera, static_cast<std::uint64_t>(i));
  const SensorOptions& o = renderer_.options();

  SourceFrame out;
  RgbdFrame& f = out.frame;
  f.color = r.color;
  f.depth = r.depth;
  f.color_camera = o.color_camera;
  f.depth_camera = o.depth_camera;
  f.T_color_depth = o.T_color_depth;
  f.stamp_s = stamp_s(i);
  f.T_world_camera_gt = T_world_camera;
  f.source = name_;
  f.index = static_cast<std::uint64_t>(i);

  SyntheticTruth& t = out.truth;
  t.index = f.index;
  t.T_world_camera = T_world_camera;
  t.blurred = r.effects.blurred;
  t.blur_px = r.effects.blur_px;
  t.noise_scale = r.effects.noise_scale;
  t.exposure_changed = r.effects.exposure_changed;
  t.gain_bgr = r.effects.gain_bgr;
  t.platform_plane = sequence_.platform_plane();
  for (const auto& b : sequence_.boxes_at(i)) {
    BoxTruth bt;
    bt.id = b.id;
    bt.part = b.part;
    bt.event = box_event_name(b.event);
    bt.is_box = b.is_box;
    bt.size_m = b.size_m;
    bt.T_world_box = b.T_world_box;
    bt.stationary = b.stationary;
    bt.fully_visible = box_fully_visible(b, o.depth_camera, T_world_camera);
    t.boxes.push_back(bt);
  }
  return out;
}

}  // namespace rgbdflow::synth
