// Fast RGB-D renderer of the analytic synthetic scenes: exact z-buffer rasterisation
// of the scene's rectangles for a depth and a colour camera (with their extrinsics),
// surface-anchored procedural textures (multi-octave value noise plus high-contrast
// shapes, mip-mapped), and a seeded depth-sensor / colour-camera model:
//   depth: range limit, sigma(z) = c0 + c2 (z - z0)^2 Gaussian noise, quantisation
//          (fixed step or stereo disparity), missing depth on grazing surfaces, dropout;
//   colour: motion blur and exposure / white-balance deviation on a share of frames.
// Frame i's random effects depend only on (seed, i). OpenCV core + imgproc only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/synthetic/scene.hpp"
#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/depth_noise.hpp"

namespace rgbdflow::synth {

enum class Quantisation { kNone, kStep, kDisparity };
/// "none" | "step" | "disparity"; throws std::invalid_argument otherwise.
Quantisation parse_quantisation(const std::string& name);

struct SensorOptions {
  PinholeCamera depth_camera{640, 480, 525, 525, 319.5, 239.5};  ///< Kinect-like
  PinholeCamera color_camera{640, 480, 525, 525, 319.5, 239.5};
  /// Depth -> colour extrinsics: p_color = T_color_depth * p_depth.
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();

  double depth_min_m = 0.1;  ///< closer depth is missing [m]
  double depth_max_m = 3.0;  ///< farther depth is missing; colour still sees it [m]
  /// sigma(z) = c0 + c2 (z - z0)^2 [m]; by default structured_light_sigma_m (types/depth_noise.hpp)
  double noise_c0_m = kStructuredLightC0_m;
  double noise_c2 = kStructuredLightC2;      ///< [1/m]
  double noise_z0_m = kStructuredLightZ0_m;  ///< [m]
  Quantisation quantisation = Quantisation::kStep;
  double quant_step_m = 0.001;       ///< kStep: depth step [m]
  double disparity_step_px = 0.125;  ///< kDisparity: disparity step [px]
  double stereo_baseline_m = 0.05;   ///< kDisparity: baseline with depth fx [m]
  double grazing_deg = 80;           ///< incidence angle above which depth is missing [deg]; >= 90 off
  double dropout_share = 0;          ///< random missing depth pixels, [0, 1]

  double blur_share = 0;      ///< share of frames with colour motion blur, [0, 1]
  double blur_px = 8;         ///< blur length [px]
  double noisy_share = 0;     ///< share of frames whose depth noise is scaled by noisy_scale
  double noisy_scale = 3;     ///< sigma multiplier on those frames
  double exposure_share = 0;  ///< share of frames with an exposure / colour deviation
  double exposure_gain_min = 0.6;
  double exposure_gain_max = 1.5;
  double color_shift = 0.08;    ///< per-channel gain deviation on those frames, relative
  double light_strength = 0.4;  ///< Lambertian share of a fixed directional light, [0, 1]

  std::uint64_t seed = 1;
  int threads = 1;  ///< > 1: cv::parallel_for_ over image bands
};

/// Defaults of each scene: 640x480 Kinect-like (room, corridor), D435-like
/// 1280x720 depth + 1920x1080 colour (boxes); 2.5 cm depth-colour baseline.
SensorOptions default_sensor(SceneKind kind);

/// The random colour effects of one frame (a function of seed and frame only).
struct FrameEffects {
  double noise_scale = 1;  ///< depth sigma multiplier (noisy_share frames: noisy_scale)
  bool blurred = false;
  double blur_px = 0;         ///< [px]
  double blur_angle_rad = 0;  ///< direction in the image
  bool exposure_changed = false;
  Eigen::Vector3d gain_bgr = Eigen::Vector3d::Ones();
};
FrameEffects frame_effects(const SensorOptions& options, std::uint64_t frame);

struct RenderedFrame {
  cv::Mat color;  ///< CV_8UC3 BGR, colour camera
  cv::Mat depth;  ///< CV_32FC1 [m] along the optical axis, 0 = missing, depth camera
  FrameEffects effects;
};

struct TextureSet;     // procedural texture tables (internal)
struct RenderBuffers;  // per-camera z-buffer and scratch (internal)

class Renderer {
 public:
  explicit Renderer(const SensorOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  [[nodiscard]] const SensorOptions& options() const { return options_; }

  /// Renders frame `frame` (seeds the effects) with the depth camera at T_world_depth.
  /// The output images are freshly allocated (safe to share); scratch buffers are reused.
  RenderedFrame render(const Scene& scene, const Eigen::Isometry3d& T_world_depth, std::uint64_t frame);

  /// Exact depth of `camera` at T_world_camera [m along z], 0 where nothing is hit,
  /// and the index of the face seen at each pixel (-1 none) when `face_ids` is given.
  cv::Mat exact_depth(const Scene& scene, const PinholeCamera& camera,
                      const Eigen::Isometry3d& T_world_camera, cv::Mat* face_ids = nullptr);

 private:
  void rasterise(const Scene& scene, const Eigen::Isometry3d& T_world_camera, RenderBuffers& b);
  SensorOptions options_;
  std::shared_ptr<const TextureSet> textures_;
  std::unique_ptr<RenderBuffers> depth_buf_;
  std::unique_ptr<RenderBuffers> color_buf_;
  std::vector<float> gauss_table_;
};

/// True when all 8 corners of the box are in front of the camera and inside its image.
bool box_fully_visible(const BoxState& box, const PinholeCamera& camera,
                       const Eigen::Isometry3d& T_world_camera);

/// Surface samples (spacing_m grid of sample_surface) seen by at least one of the
/// given depth-camera poses within [depth_min_m, depth_max_m]: the part of the
/// truth a reconstruction can be complete on. `stride` uses every stride-th pose.
std::vector<Eigen::Vector3d> sample_visible_surface(const Scene& scene, const PinholeCamera& camera,
                                                    const std::vector<Eigen::Isometry3d>& T_world_cameras,
                                                    double spacing_m, double depth_min_m, double depth_max_m,
                                                    int stride = 1);

}  // namespace rgbdflow::synth
