// Fast projective point-to-plane ICP on organised depth images (coarse-to-fine
// pyramid, Eigen): depth frame alignment of the enhanced-mapping method
// (section 3.4.1; eq. 1 back-projection, eq. 2 transform into the reference frame).
//
//   DepthPyramid ref = build_pyramid(depth_ref, camera, opts);
//   DepthPyramid cur = build_pyramid(depth_cur, camera, opts);
//   IcpResult r = align_projective(cur, ref, Eigen::Isometry3d::Identity(), opts);
//   // r.T_ref_cur maps points of `cur` into `ref`.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"

namespace rgbdflow::mapping {

enum class RobustKernel { kNone, kHuber, kTukey };
/// The kernels by name: "huber", "tukey", "none" (the default first).
inline std::vector<std::pair<std::string, RobustKernel>> robust_kernel_names() {
  return {{"huber", RobustKernel::kHuber}, {"tukey", RobustKernel::kTukey}, {"none", RobustKernel::kNone}};
}

struct IcpOptions {
  // Pyramid
  int levels = 3;                            ///< pyramid levels (level 0 = full resolution)
  std::vector<int> iterations = {4, 6, 10};  ///< per level, fine to coarse (level 0 first)
  int finest_stride = 2;                     ///< source pixel stride at level 0 (1 = every pixel)
  double min_depth_m = 0.2;                  ///< closer depth is ignored
  double max_depth_m = 6.0;                  ///< farther depth (and 65535 mm artefacts) is ignored
  double max_depth_step_rel = 0.04;  ///< neighbours differing more than this share of z are not one surface
  bool fine_normals_from_coarse = true;  ///< level-0 normals taken from level 1 (smoother, cheaper)
  // Association and weights
  double max_distance_m = 0.08;  ///< association gate at level 0; doubled per coarser level
  double min_normal_cos = 0.7;   ///< normals of associated points must agree this well
  RobustKernel kernel = RobustKernel::kHuber;
  double kernel_m = 0.01;  ///< Huber delta / Tukey c of the point-to-plane residual [m] (at 1 m)
  /// Each residual divided by the axial depth noise of its two points, relative to the
  /// noise at 1 m (structured_light_sigma_m, types/depth_noise.hpp: the model the
  /// synthetic scenes render), so that far, noisy depth weighs less; the robust kernel
  /// acts on the divided residual. The weights are scaled to a mean of one, so the
  /// information stays that of as many points. Off by default: on
  /// kitchen-300 it takes depth tracking from 37.0 to 30.9 mm ATE but the main job's
  /// final trajectory from 17.2 to 18.1 mm, kitchen-50 from 6.5 to 7.1 mm, and the room's
  /// final trajectory past its depth tracking (docs/benchmarks/mapping.md).
  bool noise_weighting = false;
  // Termination
  double stop_rotation_rad = 3e-4;   ///< early exit when the update is below both (x2 per coarser level)
  double stop_translation_m = 3e-4;  ///< [m]
  double min_inlier_share = 0.15;    ///< of the valid source pixels at level 0, for a valid result
  /// Update directions with eigenvalue below this share of the largest are left at the
  /// prediction (degenerate geometry, e.g. along a corridor). 0 = off (default): with
  /// constant-velocity prediction it fed back errors on kitchen-50 (measured, see bench).
  double weak_direction_ratio = 0.0;
  double min_condition = 1e-6;  ///< smallest / largest eigenvalue of the 6x6 system (degeneracy)
};

/// One pyramid level: vertices and normals in the camera frame, row-major; NaN = invalid.
struct DepthLevel {
  PinholeCamera camera;  ///< of this level (level 0: the depth camera)
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;
  int valid = 0;  ///< pixels with vertex and normal
};

struct DepthPyramid {
  std::vector<DepthLevel> levels;
  std::vector<cv::Mat> depth;  ///< per level, depth-range limited [m] (reused buffers)
  [[nodiscard]] bool empty() const { return levels.empty(); }
};

/// Builds the pyramid of a CV_32FC1 depth image [m] (0 = missing): 2x2 block
/// averaging of consistent depths, eq. 1 back-projection, normals from neighbours.
DepthPyramid build_pyramid(const cv::Mat& depth_m, const PinholeCamera& camera, const IcpOptions& options);
/// The same into an existing pyramid, reusing its buffers (the streaming case).
void build_pyramid(const cv::Mat& depth_m, const PinholeCamera& camera, const IcpOptions& options,
                   DepthPyramid& pyramid);

struct IcpResult {
  bool valid = false;
  std::string status;
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();
  int iterations = 0;       ///< over all levels
  int inliers = 0;          ///< associations in the last iteration at the finest level
  double inlier_share = 0;  ///< inliers / valid source pixels considered at the finest level
  double rms_m = 0;         ///< RMS point-to-plane residual of the inliers at the finest level
  std::array<int, 8> iterations_per_level{};
  /// J^T W J of the last iteration at the finest level (rotation first, then translation, in the
  /// reference frame's left-perturbation of T_ref_cur): the information of the
  /// alignment [1/rad^2, 1/m^2] up to the residual variance; zero when not reached.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  double condition = 0;  ///< smallest / largest eigenvalue of `information` (0 when not reached)
};

/// Aligns `cur` (source) to `ref` (target) starting from `T_ref_cur_guess`. With
/// source_offset n > 0 the target is coarser: its level l is aligned to the source's
/// level l + n (e.g. a model ray-cast at half resolution, n = 1); the levels of `ref`
/// are those of `cur` from n on. Iterations, association gate and stride follow the
/// source level (finest_stride applies to source level 0 only); inliers, RMS and the
/// information are those of the finest level aligned.
IcpResult align_projective(const DepthPyramid& cur, const DepthPyramid& ref,
                           const Eigen::Isometry3d& T_ref_cur_guess, const IcpOptions& options,
                           int source_offset = 0);

}  // namespace rgbdflow::mapping
