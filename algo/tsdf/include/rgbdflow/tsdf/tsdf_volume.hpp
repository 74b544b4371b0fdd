// Sparse TSDF volume on OpenVDB (distance + weight FloatGrids, optional colour
// Vec3SGrid, a score FloatGrid in winner-take-all mode). No OpenVDB type appears in
// this header: the grids live behind a pimpl, so users compile without OpenVDB.
//
// Integration (per depth frame):
//   1. allocate: every valid pixel's ray segment [d - trunc, d + trunc] is walked with
//      a 3-D DDA over 8^3 leaf blocks; the touched leaves are collected per thread,
//      merged, and created in the trees (serially: touchLeaf is not thread-safe);
//   2. update: every voxel of every touched leaf is projected into the depth image
//      (block-projective, KinectFusion style), tbb::parallel_for over leaves.
// Projective signed distance, Curless & Levoy running average:
//   sdf = D(u, v) - z_cam(x),  tsdf = min(sdf, trunc) for sdf >= -trunc,
//   F' = (W F + w tsdf) / (W + w),  W' = min(W + w, W_max),
//   w = 1, or with weight_falloff w = clamp((trunc + sdf) / (trunc - voxel), 0, 1).
// Winner-take-all (wta): a voxel keeps the observation of the best score s:
//   s > S (1 + band): replace (F' = tsdf, W' = w, S' = s);
//   s >= S / (1 + band): average as above, S' = max(S, s);   else: discard.
// Without a per-frame score the fallback is a per-pixel range confidence
//   s = 1 / sigma(z)^2, sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 [m]
// (Kinect axial noise, Nguyen, Izadi & Lovell, 3DIMPVT 2012).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/depth_noise.hpp"

namespace rgbdflow::vdb {

enum class FusionMode { kWeighted, kWta };
const char* fusion_mode_name(FusionMode mode);
/// "weighted" / "wta"; nullopt for anything else.
std::optional<FusionMode> parse_fusion_mode(const std::string& name);

/// Axial depth noise of a structured-light sensor [m] (Nguyen et al. 2012).
inline double depth_sigma_m(double z_m) { return structured_light_sigma_m(z_m); }
/// Range confidence used by wta when no per-frame score is given: 1 / sigma(z)^2.
inline double range_confidence(double z_m) {
  const double s = depth_sigma_m(z_m);
  return 1.0 / (s * s);
}

struct TsdfOptions {
  double voxel_m = 0.01;       ///< voxel edge [m]
  double truncation_m = 0.04;  ///< TSDF truncation distance [m]
  FusionMode mode = FusionMode::kWeighted;
  float max_weight = 100.0f;  ///< weight cap W_max (both modes)
  double depth_min_m = 0.1;   ///< depths outside [min, max] are missing [m]
  double depth_max_m = 4.0;
  bool color = true;  ///< keep a colour grid
  /// Allocate from every n-th pixel in u and v (Open3D's depth_sampling_stride is 4
  /// too): at 1 cm voxels an 8^3 leaf spans 8 cm; 4 px are 0.7 cm at 1 m, 2 cm at 3 m.
  int alloc_stride_px = 4;
  /// Observation weight decays linearly behind the surface, from 1 at -voxel_m to 0
  /// at -truncation_m (Bylow et al., RSS 2013): carving behind thin edges then loses
  /// against free-space observations. false: constant weight 1 (KinectFusion, Open3D).
  bool weight_falloff = true;
  double wta_band = 0.1;          ///< relative score band averaged instead of replaced
  float points_weight = 1.0f;     ///< observation weight of a triangulated point
  double points_radius_m = 0.02;  ///< a point updates voxels within this distance of its ray [m]
};

/// One depth frame to integrate (views, no copies).
struct DepthObservation {
  cv::Mat depth;  ///< CV_32FC1 [m], 0 / NaN = missing
  PinholeCamera depth_camera;
  cv::Mat color;               ///< CV_8UC3 BGR, may be empty
  PinholeCamera color_camera;  ///< ignored when color is empty
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::optional<double> score;  ///< wta: per-frame quality; nullopt -> range confidence
};

/// A depth map from another source than the sensor, e.g. dense stereo from colour, with
/// a per-pixel depth uncertainty: the far field beyond the sensor's range.
struct FarFieldObservation {
  cv::Mat depth;    ///< CV_32FC1 [m] along the camera z, 0 / NaN = missing
  cv::Mat sigma_m;  ///< CV_32FC1 [m] depth standard deviation per pixel (> 0 where depth)
  PinholeCamera camera;
  cv::Mat color;  ///< CV_8UC3 BGR of the same camera and size, may be empty
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

/// How far-field depth enters the map. It never overrides the sensor inside the
/// sensor's range: pixels at z <= near_m are not used, a voxel whose weight already
/// exceeds max_voxel_weight (a sensor observation counts 1) is left alone, and each
/// pixel counts w = min(1, (sigma_ref / sigma)^2) of one sensor observation, with
/// sigma = z^2 sigma_px / (f b) of the stereo pair (sigma_m). In wta mode its score is
/// w / sigma_ref^2 (the sensor's 1 / sigma(z)^2 at near_m for sigma_ref = 0).
struct FarFieldOptions {
  double near_m = 3.0;            ///< the sensor's range: nearer depth is not fused [m]
  double far_m = 8.0;             ///< farther depth is not fused [m]
  double sigma_ref_m = 0.0;       ///< weight reference [m]; 0 = depth_sigma_m(near_m)
  float max_voxel_weight = 1.0f;  ///< voxels above this weight are not changed
};

struct IntegrateResult {
  bool integrated = false;  ///< false: nothing changed (see status)
  std::string status;       ///< why not, e.g. "no valid depth pixel"
  std::int64_t valid_pixels = 0;
  std::int64_t leaves_touched = 0;
  std::int64_t leaves_allocated = 0;
  std::int64_t voxels_updated = 0;
  double alloc_ms = 0;
  double update_ms = 0;
};

struct TsdfStats {
  std::int64_t active_voxels = 0;
  std::int64_t leaf_count = 0;
  std::size_t memory_bytes = 0;  ///< all grids, OpenVDB's own accounting
  std::int64_t frames_integrated = 0;
  std::int64_t frames_skipped = 0;  ///< empty / all-invalid frames (changed nothing)
  std::int64_t points_integrated = 0;
  std::int64_t far_field_integrated = 0;                 ///< far-field depth maps that changed the map
  Eigen::Vector3d bbox_min_m = Eigen::Vector3d::Zero();  ///< of active voxels (world)
  Eigen::Vector3d bbox_max_m = Eigen::Vector3d::Zero();
};

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;           ///< counter-clockwise seen from free space
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< RGB per vertex; empty without colour
};

struct MeshOptions {
  double adaptivity = 0.0;  ///< volumeToMesh adaptivity in [0, 1]; 0 = uniform
  float min_weight = 0.0f;  ///< cells with a corner weight <= this are not meshed
};

struct RenderOptions {
  int width = 640;          ///< [px]
  int height = 480;         ///< [px]
  double fov_y_deg = 60.0;  ///< vertical field of view [deg]
  /// Viewpoint; nullopt = automatic: view_hint when given (e.g. a middle frame's
  /// pose, seen with this field of view), else looking along +z at the map's centre
  /// from far enough for the whole bounding box to be in view.
  std::optional<Eigen::Isometry3d> T_world_camera;
  std::optional<Eigen::Isometry3d> view_hint;
  bool use_color = true;
};

struct RenderResult {
  cv::Mat image;  ///< CV_8UC3 BGR
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::int64_t hit_pixels = 0;
};

/// How the ray-cast takes a surface normal.
enum class RaycastNormals {
  kCellGradient,       ///< analytic gradient of the trilinear cell at the hit (its eight corners)
  kCentralDifference,  ///< central differences of trilinear samples half a voxel to each side
};

/// Ray-cast of the zero level set into a pinhole camera (KinectFusion's model
/// prediction for frame-to-model tracking).
struct RaycastOptions {
  double min_depth_m = 0.2;  ///< rays start at this camera depth [m]
  double max_depth_m = 4.0;  ///< and end at this one [m]
  float min_weight = 0.0f;   ///< voxels with weight <= this count as unobserved
  /// Optional CV_32FC1 depth [m] of the same size (e.g. the frame about to be aligned):
  /// where > 0, the ray is searched in [hint - hint_margin_m, hint + hint_margin_m]
  /// instead of [min_depth_m, max_depth_m].
  cv::Mat start_hint;
  double hint_margin_m = 0.2;  ///< [m]
  bool hinted_only = false;    ///< cast only the pixels with a hint (others: no surface)
  RaycastNormals normals = RaycastNormals::kCellGradient;
};

struct RaycastResult {
  cv::Mat depth;    ///< CV_32FC1 camera depth z of the first front-face crossing [m], 0 = none
  cv::Mat normals;  ///< CV_32FC3 unit normals (TSDF gradient) in the camera frame, towards the
                    ///< camera; NaN where depth is 0
  std::int64_t hit_pixels = 0;
};

struct IoResult {
  bool ok = false;
  std::string error;
};

/// A sparse TSDF. Not thread-safe for concurrent writers; integrate() parallelises
/// internally with TBB (the caller's arena, no own thread pool).
class TsdfVolume {
 public:
  static constexpr int kLeafDim = 8;  ///< voxels per leaf edge (OpenVDB FloatTree leaf)
  static constexpr int kLeafVoxels = kLeafDim * kLeafDim * kLeafDim;

  explicit TsdfVolume(const TsdfOptions& options);
  ~TsdfVolume();
  TsdfVolume(TsdfVolume&&) noexcept;
  TsdfVolume& operator=(TsdfVolume&&) noexcept;
  TsdfVolume(const TsdfVolume&) = delete;
  TsdfVolume& operator=(const TsdfVolume&) = delete;

  /// Deep copy (snapshot for an immutable downstream payload).
  [[nodiscard]] std::unique_ptr<TsdfVolume> clone() const;

  /// Integrates one depth frame. An empty or all-invalid frame changes nothing and
  /// is counted in stats().frames_skipped.
  IntegrateResult integrate(const DepthObservation& obs);

  /// Fuses a far-field depth map (see FarFieldOptions): the projective update of
  /// integrate() with per-pixel weights, restricted to (near_m, far_m].
  IntegrateResult integrate_far_field(const FarFieldObservation& obs, const FarFieldOptions& options);

  /// Fuses isolated surface points (e.g. triangulated colour points beyond the depth
  /// range): voxels within points_radius_m of the ray origin -> point and within
  /// +-trunc of the point along it get the distance along that ray (a small disc
  /// facing the origin). colors: RGB, empty or one per point.
  IntegrateResult integrate_points(const std::vector<Eigen::Vector3f>& points_world,
                                   const std::vector<std::array<std::uint8_t, 3>>& colors,
                                   const Eigen::Vector3d& origin_world,
                                   std::optional<double> score = std::nullopt);

  [[nodiscard]] const TsdfOptions& options() const;
  [[nodiscard]] TsdfStats stats() const;

  /// Trilinear TSDF at a world point [m]; nullopt where a corner is unobserved.
  [[nodiscard]] std::optional<float> tsdf_at(const Eigen::Vector3d& p_world) const;
  /// Weight of the voxel nearest to a world point (0 = unobserved).
  [[nodiscard]] float weight_at(const Eigen::Vector3d& p_world) const;

  /// Origins (voxel index of the leaf's min corner) of leaves changed since the last
  /// call, sorted; clears the set.
  std::vector<Eigen::Vector3i> take_dirty_blocks();
  /// Copies one leaf (kLeafVoxels values, index (x * 64 + y * 8 + z) from the origin).
  /// Unobserved voxels have weight 0. rgb (3 * kLeafVoxels, RGB) may be null; it is
  /// zero without colour. False when the leaf does not exist.
  bool read_block(const Eigen::Vector3i& origin, float* tsdf, float* weight,
                  std::uint8_t* rgb = nullptr) const;

  /// Visits every observed voxel: index (world = index * voxel_m), tsdf [m], weight.
  void for_each_voxel(const std::function<void(const Eigen::Vector3i&, float, float)>& fn) const;

  /// Triangle mesh of the zero level set by openvdb::tools::VolumeToMesh, restricted
  /// to cells whose eight corners are observed.
  [[nodiscard]] Mesh extract_mesh(const MeshOptions& options = {}) const;

  /// Shaded picture of the zero level set: raycast() into a pinhole camera of the
  /// options' field of view over the camera depths the map's box spans, Lambert shading
  /// from its normals, the colour grid's colour at each hit.
  [[nodiscard]] RenderResult render(const RenderOptions& options) const;

  /// Depth and normal maps of the zero level set seen by a pinhole camera at
  /// T_world_camera (any resolution: the tracker casts at the pyramid level it aligns
  /// to). Per pixel the ray is marched (never-allocated space skipped by 128^3 internal
  /// node or 8^3 leaf; steps of 0.8 of the trilinear TSDF, at most 0.8 truncation, at
  /// least half a voxel); the first positive -> negative crossing is bracketed and its
  /// zero found by regula falsi (Illinois) on the trilinear TSDF to 2 % of a voxel.
  /// Every sample needs eight observed corners. Rows in parallel (TBB); deterministic
  /// (pixels are independent).
  [[nodiscard]] RaycastResult raycast(const Eigen::Isometry3d& T_world_camera, const PinholeCamera& camera,
                                      const RaycastOptions& options = {}) const;

  /// Writes all grids to a .vdb file (openvdb::io::File) with metadata
  /// rgbdflow_voxel_m, rgbdflow_truncation_m, rgbdflow_mode: "tsdf" (level set, m),
  /// "weight", "score" (wta) and the colour as "Cd" (Vec3f, RGB in 0-1, the OpenVDB /
  /// Houdini convention; load() also reads the 0-255 "color" grid of older files).
  IoResult save(const std::string& path) const;
  /// Reads a file written by save(); nullptr and `error` filled on failure.
  static std::unique_ptr<TsdfVolume> load(const std::string& path, IoResult* result = nullptr);

 private:
  struct Impl;
  explicit TsdfVolume(std::unique_ptr<Impl> impl);
  /// integrate() over [dmin, dmax] with an optional per-pixel weight image (CV_32FC1,
  /// 0 = skip) whose wta score is weight * weight_score, not changing voxels above
  /// max_voxel_weight.
  IntegrateResult integrate_impl(const DepthObservation& obs, double dmin, double dmax, const cv::Mat* weight,
                                 float weight_score, float max_voxel_weight);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rgbdflow::vdb
