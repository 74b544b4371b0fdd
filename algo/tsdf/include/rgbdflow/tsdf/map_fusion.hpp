// The fusion of one RGB-D stream into a TsdfVolume: where each frame's pose comes from
// (an estimate or the frame's ground truth; a frame without one is counted and not
// fused), quality gating, triangulated points beyond the depth range, far-field stereo
// depth (FarFieldOptions: never over the sensor), the cadence of map snapshots and
// incremental updates, and the files of the finished map (map.vdb, mesh.ply,
// preview.png), and the re-integration at end of stream: with `reintegrate: final`
// every fused frame is kept compact (FrameStore) and, once the final poses have come
// (FusionStep::final_pose, each on a step of its own), finish() fuses them again at
// those poses into a fresh volume, which becomes the map. Plain types in and out (rgbdflow/types); vdb_fusion
// is its adapter.
//
//   MapFusion fusion(TsdfOptions{}, MapFusionOptions{});
//   for (each step) { StepResult r = fusion.step({seq, &frame, &pose}); /* r.warnings, r.update, r.map */ }
//   FinishResult f = fusion.finish(0.0);
//   std::string errors = fusion.write_files(MapFileOptions{}, *f.mesh, resolve_path);
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/tsdf/frame_store.hpp"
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

enum class Reintegrate {
  kOff,    ///< the map is fused once, at the streaming poses
  kFinal,  ///< kept frames are fused again at their final poses at end of stream
};

struct MapFusionOptions {
  PoseSource pose_source = PoseSource::kInput;
  double stereo_far_m = 8.0;             ///< far-field depth beyond this is not fused [m]
  float stereo_max_voxel_weight = 1.0f;  ///< far field leaves voxels above this weight (1 = one frame)
  int frame_stride = 1;                  ///< fuse the depth of frames whose seq is a multiple of this
  int map_every = 0;                     ///< steps between TsdfMap snapshots (deep copies); 0 = at the end
  int update_every = 10;                 ///< steps between MapUpdates (changes accumulate); 0 = never
  Reintegrate reintegrate = Reintegrate::kOff;
  double reintegrate_budget_mb = 2048;                   ///< memory of the kept frames at most [MB]
  DepthStorage reintegrate_depth = DepthStorage::kZstd;  ///< how a kept frame's depth is stored
  ColorStorage reintegrate_color = ColorStorage::kJpeg;  ///< how a kept frame's colour is stored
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
  /// The final pose of frame `seq` (Reintegrate::kFinal), usually alone on its step.
  const PoseStamped* final_pose = nullptr;
};

/// Which of a fusion's optional inputs are connected (for check_options).
struct FusionInputs {
  bool pose = false;
  bool final_pose = false;
};

/// The problems of a configuration, each as (parameter, what is wrong and what was
/// expected); empty when it is consistent.
std::vector<std::pair<std::string, std::string>> check_options(const TsdfOptions& tsdf,
                                                               const MapFusionOptions& fusion,
                                                               const MapFileOptions& files,
                                                               const FusionInputs& in);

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
  [[nodiscard]] const FrameStore& store() const { return store_; }
  /// Frames fused again at their final poses by finish() (0: re-integration did not run).
  [[nodiscard]] std::int64_t frames_reintegrated() const { return reintegrated_; }
  [[nodiscard]] std::int64_t frames_without_final_pose() const { return no_final_; }
  [[nodiscard]] double reintegrate_ms() const { return reintegrate_ms_; }

 private:
  [[nodiscard]] TsdfMap snapshot(std::shared_ptr<const TsdfVolume> v) const;
  std::shared_ptr<const MapUpdate> take_update();
  /// finish()'s re-integration: a fresh volume from the kept frames at their final
  /// poses, or (with the reason in `warnings`) the streaming volume left as it is.
  void reintegrate(std::vector<std::string>& warnings);

  /// Points as they were fused, for the re-integration: world frame, or the camera
  /// frame of the pose of `pose_seq`.
  struct KeptPoints {
    std::vector<Eigen::Vector3f> points;
    std::vector<std::array<std::uint8_t, 3>> colors;
    bool world = true;
    std::uint64_t pose_seq = 0;
    Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< the streaming pose
    std::optional<double> score;
  };

  MapFusionOptions opt_;
  FarFieldOptions far_;
  std::shared_ptr<TsdfVolume> volume_;
  std::int64_t steps_ = 0, frames_in_ = 0, gated_ = 0, no_pose_ = 0;
  std::uint64_t revision_ = 0;
  std::optional<Eigen::Isometry3d> last_pose_;
  std::uint64_t last_pose_seq_ = 0;
  FrameStore store_;
  std::vector<KeptPoints> kept_points_;
  /// Far-field depth as it was fused (a copy), moved at the re-integration by its
  /// keyframe's correction final * streaming^-1.
  struct KeptFarField {
    std::uint64_t ref_seq = 0;
    cv::Mat depth, sigma_m, color;
    PinholeCamera camera;
    Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  };
  std::vector<KeptFarField> kept_far_;
  std::map<std::uint64_t, Eigen::Isometry3d> final_;      ///< seq -> final T_world_camera
  std::map<std::uint64_t, Eigen::Isometry3d> streaming_;  ///< seq -> streaming T_world_camera (kept)
  std::int64_t invalid_final_ = 0, unused_final_ = 0, reintegrated_ = 0, no_final_ = 0;
  double reintegrate_ms_ = 0, store_ms_ = 0;
  bool full_update_ = false;              ///< the next update carries the whole (re-integrated) map
  std::vector<Eigen::Isometry3d> poses_;  ///< of the fused frames (preview viewpoint)
};

}  // namespace rgbdflow::vdb
