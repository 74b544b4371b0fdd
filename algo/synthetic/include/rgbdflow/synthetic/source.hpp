// The synthetic RGB-D dataset as a frame source (the synthetic_rgbd node): its
// options, where 0 / -1 stand for the scene's default, resolved into the scene's
// sequence (sequence_options) and the sensor model (sensor_options); frame i
// assembled as an RgbdFrame with its SyntheticTruth. Frame i depends only on the
// options and i.
#pragma once

#include <cstdint>
#include <string>

#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/synthetic/scene.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow/types/synthetic.hpp"

namespace rgbdflow::synth {

/// Depth quantisation as chosen: the scene's (step; boxes: disparity) or one of them.
enum class QuantisationChoice { kSceneDefault, kNone, kStep, kDisparity };
enum class BoxMode { kSingle, kMixed };  ///< SequenceOptions::box_mixed

struct SourceOptions {
  SceneKind scene = SceneKind::kRoom;
  int frames = -1;         ///< frames to emit; -1: the scene's (240, 300, 600)
  int path_frames = -1;    ///< frames the path is sampled into; -1: = frames, 0: the scene's
  int width = 0;           ///< depth image [px]; 0: the scene's (640; boxes 1280), same FOV
  int height = 0;          ///< [px]; 0: the scene's (480; boxes 720)
  int color_width = 0;     ///< colour image [px]; 0: the scene's (640; boxes 1920)
  int color_height = 0;    ///< [px]; 0: the scene's (480; boxes 1080)
  double baseline_m = -1;  ///< depth -> colour offset along x [m]; -1: 0.025 (boxes 0.015)
  double depth_min_m = 0.1;
  double depth_max_m = 3.0;
  double noise_c0_m = -1;  ///< sigma(z) = c0 + c2 (z - z0)^2 [m]; -1: 0.0012 (boxes 0.0001)
  double noise_c2 = -1;    ///< [1/m]; -1: 0.0019 (boxes 0.0025)
  double noise_z0_m = -1;  ///< [m]; -1: 0.4 (boxes 0)
  QuantisationChoice quantisation = QuantisationChoice::kSceneDefault;
  double quant_step_m = 0.001;
  double disparity_step_px = 0.03125;
  double stereo_baseline_m = 0.05;
  double grazing_deg = 80;
  double dropout_share = 0;
  double blur_share = 0;
  double blur_px = 8;
  double noisy_share = 0;
  double noisy_scale = 3;
  double exposure_share = 0;
  double exposure_gain_min = 0.6;
  double exposure_gain_max = 1.5;
  int seed = 1;     ///< every random effect and the box placements
  double fps = 30;  ///< stamp of frame i = i / fps [Hz]
  double camera_height_m = 0.3;
  int box_empty_frames = 10;
  int box_move_frames = 10;
  int box_still_frames = 30;
  BoxMode box_mode = BoxMode::kSingle;
  int threads = 1;  ///< render threads (cv::parallel_for_); 1: none
};

/// The scene, its path (sampled into path_frames, see SourceOptions) and box timing.
SequenceOptions sequence_options(const SourceOptions& options);
/// The scene's sensor defaults (default_sensor) with every option that is set.
SensorOptions sensor_options(const SourceOptions& options);
/// "single" | "pair" | "border" | "non_box" (BoxTruth::event).
const char* box_event_name(BoxEvent event);

/// An RGB-D frame and its ground truth.
struct SourceFrame {
  RgbdFrame frame;
  SyntheticTruth truth;
};

class Source {
 public:
  explicit Source(const SourceOptions& options);

  /// Frames of the sequence: `frames` (the scene's when -1), at most the path's.
  [[nodiscard]] int frames() const { return frames_; }
  [[nodiscard]] double stamp_s(int i) const { return i / fps_; }
  [[nodiscard]] const Sequence& sequence() const { return sequence_; }
  [[nodiscard]] const SensorOptions& sensor() const { return renderer_.options(); }

  /// Renders frame i: colour, depth [m], both cameras, T_color_depth, the exact pose
  /// (depth camera -> world), stamp i / fps, source "synthetic:<scene>"; the truth of
  /// the effects applied and, for boxes, the boxes present.
  SourceFrame render(int i);

 private:
  Sequence sequence_;
  Renderer renderer_;
  int frames_ = 0;
  double fps_ = 30;
  std::string name_;
};

}  // namespace rgbdflow::synth
