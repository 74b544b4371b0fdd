// The fusion of one RGB-D stream into a TsdfVolume: where each frame's pose comes from
// (an estimate or the frame's ground truth; a frame without one is counted and not
// fused), quality gating, triangulated points beyond the depth range, far-field stereo
// depth (FarFieldOptions: never over the sensor), the cadence of map snapshots and
// incremental updates, and the files of the finished map (map.vdb, mesh.ply,
// preview.png). Plain types in and out (rgbdflow/types); vdb_fusion is its adapter.
//
//   MapFusion fusion(TsdfOptions{}, MapFusionOptions{});
//   for (each step) { StepResult r = fusion.step({seq, &frame, &pose}); /* r.warnings, r.update, r.map */ }
//   FinishResult f = fusion.finish(0.0);
//   std::string errors = fusion.write_files(MapFileOptions{}, *f.mesh, resolve_path);
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/tsdf/tsdf_volume.hpp"
#include "rgbdflow/types/quality.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow/types/stereo.hpp"
#include "rgbdflow/types/tsdf.hpp"

namespace rgbdflow::vdb {

enum class PoseSource {
  kInput,        ///< the estimated pose given with the frame; frames without one are not fused
  kGroundTruth,  ///< the frame's own ground truth (evaluation)
};

struct MapFusionOptions {
  PoseSource pose_source = PoseSource::kInput;
  double stereo_far_m = 8.0;             ///< far-field depth beyond this is not fused [m]
  float stereo_max_voxel_weight = 1.0f;  ///< far field leaves voxels above this weight (1 = one frame)
  int frame_stride = 1;                  ///< fuse the depth of frames whose seq is a multiple of this
  int map_every = 0;                     ///< steps between TsdfMap snapshots (deep copies); 0 = at the end
  int update_every = 10;                 ///< steps between MapUpdates (changes accumulate); 0 = never
};

/// The files of the finished map; relative paths are resolved by the caller, "" = none.
struct MapFileOptions {
  std::string vdb_file = "map.vdb";          ///< OpenVDB file (TsdfVolume::save)
  std::string mesh_file = "mesh.ply";        ///< binary PLY of the zero level set
  std::string preview_file = "preview.png";  ///< ray-cast preview picture
  double mesh_adaptivity = 0.0;              ///< volumeToMesh adaptivity in [0, 1]
  int preview_width = 640;                   ///< [px]
  int preview_height = 480;                  ///< [px]
  double preview_fov_deg = 60.0;             ///< vertical field of view [deg]
  /// Preview T_world_camera as tx ty tz qx qy qz qw; empty = along the middle fused
  /// frame's optical axis.
  std::vector<double> preview_pose;
};

/// What one step of the stream brought; null = nothing on that input.
struct FusionStep {
  std::uint64_t seq = 0;
  const RgbdFrame* frame = nullptr;
  const PoseStamped* pose = nullptr;    ///< PoseSource::kInput
  const Quality* quality = nullptr;     ///< gated: the step's frame and points are skipped
  const PointCloud* points = nullptr;   ///< frame "world", or "camera" (the last pose's)
  const StereoDepth* stereo = nullptr;  ///< far-field depth
};

struct StepResult {
  std::vector<std::string> warnings;        ///< frames not fused and why
  std::shared_ptr<const MapUpdate> update;  ///< when due and something changed
  std::shared_ptr<const TsdfMap> map;       ///< when due (a snapshot)
};

struct FinishResult {
  std::vector<std::string> warnings;        ///< frames without a pose, counted
  std::shared_ptr<const MapUpdate> update;  ///< the last changes (update_every > 0)
  std::shared_ptr<const TsdfMap> map;       ///< the final map (shares the volume)
  std::shared_ptr<const TriangleMesh> mesh;
};

class MapFusion {
 public:
  MapFusion(const TsdfOptions& tsdf, const MapFusionOptions& options);

  StepResult step(const FusionStep& in);
  /// End of stream: the final map, update and mesh. Nothing is fused afterwards.
  FinishResult finish(double mesh_adaptivity);
  /// Writes the files (each atomically; every one is attempted). Returns the errors
  /// joined by "; ", "" when all were written. No preview of an empty map.
  std::string write_files(const MapFileOptions& files, const TriangleMesh& mesh,
                          const std::function<std::string(const std::string&)>& resolve_path) const;
  /// "the map is empty: none of N frames was fused (...)" when frames came and none was
  /// fused, else "".
  [[nodiscard]] std::string empty_map_error() const;

  [[nodiscard]] const TsdfVolume& volume() const { return *volume_; }
  [[nodiscard]] std::int64_t frames_in() const { return frames_in_; }
  [[nodiscard]] std::int64_t frames_without_pose() const { return no_pose_; }
  [[nodiscard]] std::int64_t frames_gated() const { return gated_; }

 private:
  [[nodiscard]] TsdfMap snapshot(std::shared_ptr<const TsdfVolume> v) const;
  std::shared_ptr<const MapUpdate> take_update();

  MapFusionOptions opt_;
  FarFieldOptions far_;
  std::shared_ptr<TsdfVolume> volume_;
  std::int64_t steps_ = 0, frames_in_ = 0, gated_ = 0, no_pose_ = 0;
  std::uint64_t revision_ = 0;
  std::optional<Eigen::Isometry3d> last_pose_;
  std::vector<Eigen::Isometry3d> poses_;  ///< of the fused frames (preview viewpoint)
};

}  // namespace rgbdflow::vdb
