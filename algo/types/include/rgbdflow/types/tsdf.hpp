// Map payloads of vdb_fusion: the sparse TSDF map itself (an opaque handle, so no
// OpenVDB header leaks into users of this file) and incremental map updates (the
// leaf blocks changed since the previous update, for rgbdflow/map/update over DDS).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rgbdflow {

namespace vdb {
class TsdfVolume;  // rgbdflow/tsdf/tsdf_volume.hpp (library rgbdflow_tsdf, algo/tsdf)
}

/// A snapshot of the TSDF map. To query it (tsdf_at, extract_mesh, render, save),
/// include "rgbdflow/tsdf/tsdf_volume.hpp" and link rgbdflow_tsdf.
struct TsdfMap {
  std::shared_ptr<const vdb::TsdfVolume> volume;  ///< immutable once emitted
  double voxel_m = 0;                             ///< [m]
  double truncation_m = 0;                        ///< [m]
  std::string mode;                               ///< "weighted" | "wta"
  std::int64_t active_voxels = 0;
  std::int64_t leaf_count = 0;    ///< 8^3-voxel blocks allocated
  std::int64_t memory_bytes = 0;  ///< all grids (OpenVDB's accounting)
  std::int64_t frames_integrated = 0;
  std::int64_t frames_skipped = 0;  ///< empty / all-invalid frames, no pose: changed nothing
  std::int64_t frames_gated = 0;    ///< skipped because their Quality was gated
  std::int64_t points_integrated = 0;
  Eigen::Vector3d bbox_min_m = Eigen::Vector3d::Zero();  ///< active voxels, world [m]
  Eigen::Vector3d bbox_max_m = Eigen::Vector3d::Zero();
  std::uint64_t revision = 0;  ///< frames integrated when the snapshot was taken
  /// Re-integration at end of stream (vdb_fusion reintegrate: final): frames fused again
  /// at their final poses (0: it did not run, the map is the streaming one), the time it
  /// took [ms, wall], the bytes the kept frames took in memory and the CPU time spent
  /// keeping (encoding) them while streaming [ms].
  std::int64_t frames_reintegrated = 0;
  double reintegrate_ms = 0;
  std::int64_t store_bytes = 0;
  double store_ms = 0;
};

/// One 8x8x8 leaf block; voxel i = x * 64 + y * 8 + z from `origin` (index space,
/// world = index * voxel_m). Mirrors schemas/msgs/MapUpdate.idl LeafBlock.
struct MapBlock {
  std::array<std::int32_t, 3> origin{};
  std::vector<float> tsdf;                     ///< 512 values [m]
  std::vector<float> weight;                   ///< 512 values, 0 = unobserved
  std::vector<std::uint8_t> rgb;               ///< empty or 3 * 512 (RGB)
  std::array<std::uint8_t, 64> active_mask{};  ///< bit i % 8 of byte i / 8: voxel i observed
};

/// The blocks changed since the previous update (or the whole map when `full`).
struct MapUpdate {
  std::string grid_name = "tsdf";
  double voxel_m = 0;
  double truncation_m = 0;
  std::uint64_t revision = 0;  ///< update counter of the map
  bool full = false;
  std::vector<MapBlock> blocks;
};

}  // namespace rgbdflow
