// Two-view plane-sweep stereo with known poses: the dense depth of a reference
// keyframe from its colour image and one other keyframe's (the PMVS role of the
// enhanced-mapping method, for the far field the depth sensor does not reach).
//
// Why a plane sweep and not rectification + semi-global matching: the keyframes of a
// walk through a corridor or a room move mostly along the viewing direction, so the
// epipole lies inside the image. cv::stereoRectify then rotates both views by ~90 deg
// to make the baseline horizontal and the rectified images no longer show the scene.
// A sweep of fronto-parallel planes through the reference view (Collins 1996;
// Gallup et al., CVPR 2007) needs no rectification and works for any baseline
// direction; the depth it finds is metric because the poses are.
//
// For each plane z_k (uniform in inverse depth between min_depth_m and max_depth_m,
// spaced so that no pixel moves more than step_px between neighbouring planes):
//   H_k = K_src (R + t n^T / z_k) K_ref^-1,  n = (0, 0, 1),  (R, t) = T_src_ref     // Eq. (1)
//   cost_k(x) = 1 - ZNCC_w(I_ref, I_src o H_k)(x)  (window w x w, exposure-invariant) // Eq. (2)
// Per pixel: the best plane, refined by a parabola over its neighbours in inverse depth;
// a pixel gets a depth only if
//   - not measured by the depth sensor (View::sensor_depth, when given; a pixel whose
//     3x3 working-resolution neighbourhood holds a sensor measurement is skipped),
//   - texture: the grey-level standard deviation of its window >= min_texture,
//   - photo-consistency: ZNCC >= min_zncc,
//   - uniqueness: the second-best local minimum of the cost curve is >= uniqueness above,
//   - left-right consistency (lr_check): the same sweep from the other view, its depth
//     projected back, agrees within lr_max_px reprojection error,
//   - uncertainty: sigma_z / z <= max_rel_sigma, where
//       sigma_z = match_sigma_px / |d x_src / d z|                                   // Eq. (3)
//     (the image motion in the other view per metre of depth; for a baseline b
//     perpendicular to the ray this is sigma_z = z^2 sigma_px / (f b)).
// A pair whose baseline cannot reach max_rel_sigma at max_depth_m even perpendicular to
// the ray (b < max_depth^2 sigma_px / (f max_rel_sigma max_depth)) is refused with the
// reason in the result.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"

namespace rgbdflow::stereo {

/// One view: a colour (or grey) image, its camera and its pose, and optionally the
/// depth sensor's frame taken with it.
struct View {
  cv::Mat image;         ///< CV_8UC3 BGR or CV_8UC1
  PinholeCamera camera;  ///< of `image`
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  /// Sensor depth (CV_32FC1 [m], 0 = none) of `sensor_camera`, may be empty. A pixel
  /// the sensor measured is not matched: the sensor covers it (and a surface nearer
  /// than min_depth_m would otherwise take a wrong plane inside the range).
  cv::Mat sensor_depth;
  PinholeCamera sensor_camera;
  Eigen::Isometry3d T_camera_sensor = Eigen::Isometry3d::Identity();  ///< sensor -> this camera
};

struct SweepOptions {
  double scale = 0.5;        ///< working resolution relative to the reference image
  double min_depth_m = 2.5;  ///< nearest plane [m]
  double max_depth_m = 8.0;  ///< the wanted depth: farther matches are dropped [m]
  /// Sweep on to infinity (inverse depth 0) and drop matches beyond max_depth_m, instead
  /// of ending the sweep at max_depth_m: a surface farther than max_depth_m then finds
  /// its own plane instead of a wrong one inside the range.
  bool sweep_to_infinity = false;
  bool skip_sensor_pixels = true;  ///< leave pixels the sensor measured to it (View::sensor_depth)
  double step_px = 1.0;            ///< largest image motion between neighbouring planes [px, working res]
  int max_planes = 64;             ///< cap on the number of planes
  int window_px = 7;               ///< ZNCC window edge [px, working res], odd
  double min_texture = 4.0;        ///< grey-level std-dev of the window, 0..255 [grey levels]
  double min_zncc = 0.5;           ///< photo-consistency threshold
  double uniqueness = 0.1;         ///< second-best local minimum of 1 - ZNCC must lie this much higher
  bool lr_check = true;            ///< sweep from the other view too and keep consistent pixels
  double lr_max_px = 1.0;          ///< left-right reprojection tolerance [px, working res]
  double match_sigma_px = 0.3;     ///< matching noise for sigma_z [px, working res]
  double max_rel_sigma = 0.05;     ///< drop pixels (and refuse pairs) with sigma_z / z above this
};

struct SweepResult {
  bool ok = false;               ///< false: refused or failed (see status); depth maps empty
  std::string status;            ///< why not, e.g. the baseline needed for the wanted depth
  PinholeCamera camera;          ///< of the maps below (reference view at working resolution)
  cv::Mat depth;                 ///< CV_32FC1 [m], 0 = no depth
  cv::Mat sigma_m;               ///< CV_32FC1 sigma_z [m], 0 where no depth
  cv::Mat confidence;            ///< CV_32FC1 [0, 1], 0 where no depth
  cv::Mat color;                 ///< reference image at working resolution (BGR, or grey as given)
  double baseline_m = 0;         ///< distance of the camera centres [m]
  double needed_baseline_m = 0;  ///< smallest baseline that can reach max_rel_sigma at max_depth_m
  int planes = 0;
  std::int64_t pixels = 0;          ///< pixels of the working image
  std::int64_t valid_pixels = 0;    ///< with a depth
  std::int64_t sensor_covered = 0;  ///< not matched: the sensor measured the pixel
  std::int64_t low_texture = 0;     ///< rejected: texture
  std::int64_t ambiguous = 0;       ///< rejected: ZNCC, uniqueness or range border
  std::int64_t beyond = 0;          ///< rejected: matched beyond max_depth_m
  std::int64_t inconsistent = 0;    ///< rejected: left-right check
  std::int64_t uncertain = 0;       ///< rejected: sigma_z / z
  double cpu_ms = 0;                ///< thread CPU time of the call [ms]
};

/// Dense depth of `ref` from `ref` and `src`. Throws std::invalid_argument only on
/// programmer error (empty images, bad options); data problems come back in the result.
SweepResult plane_sweep(const View& ref, const View& src, const SweepOptions& options = {});

/// The smallest baseline [m] for which sigma_z / z <= max_rel_sigma at max_depth_m is
/// possible (baseline perpendicular to the ray) with focal length fx_px at working res.
double needed_baseline_m(const SweepOptions& options, double fx_px);

}  // namespace rgbdflow::stereo
