// Private to the vdb_fusion algorithm library: the pimpl of TsdfVolume. Included
// only by the algo .cpp files, never by a public header (it pulls in OpenVDB).
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <openvdb/openvdb.h>

#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow::vdb {

using FloatLeaf = openvdb::FloatGrid::TreeType::LeafNodeType;
using ColorLeaf = openvdb::Vec3SGrid::TreeType::LeafNodeType;

/// The leaves of all grids at one origin: the same voxel offset addresses the same
/// voxel in each, so the hot loop works on raw leaf buffers.
struct LeafSlot {
  openvdb::Coord origin;
  FloatLeaf* tsdf = nullptr;
  FloatLeaf* weight = nullptr;
  FloatLeaf* score = nullptr;  ///< wta only
  ColorLeaf* color = nullptr;  ///< with colour only
};

struct TsdfVolume::Impl {
  TsdfOptions opt;
  openvdb::FloatGrid::Ptr tsdf;
  openvdb::FloatGrid::Ptr weight;
  openvdb::FloatGrid::Ptr score;
  openvdb::Vec3SGrid::Ptr color;

  std::vector<LeafSlot> slots;
  std::unordered_map<std::uint64_t, std::uint32_t> slot_of;  ///< leaf key -> slot
  std::vector<std::uint8_t> dirty_flag;                      ///< per slot
  std::vector<std::uint32_t> dirty_list;

  std::int64_t frames_integrated = 0;
  std::int64_t frames_skipped = 0;
  std::int64_t points_integrated = 0;
  std::int64_t far_field_integrated = 0;

  explicit Impl(const TsdfOptions& o);
  /// Creates the grids (empty) for the options.
  void make_grids();
  /// The slot of the leaf with this origin, created in every grid if missing.
  std::uint32_t slot_for(const openvdb::Coord& leaf_origin);
  /// Rebuilds slots from the tsdf tree (after load / clone), creating missing leaves.
  void rebuild_slots();
  void mark_dirty(std::uint32_t slot);
  /// Removes the slots first + k with drop[k] (and their leaves in every grid);
  /// returns the new index of every kept slot first + k.
  std::vector<std::uint32_t> drop_new_slots(std::size_t first, const std::vector<std::uint8_t>& drop);
};

/// Packs a leaf origin (multiple of 8) into a 64-bit key, 21 bits per axis.
inline std::uint64_t leaf_key(int lx, int ly, int lz) {
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  constexpr int kOff = 1 << 20;
  return ((static_cast<std::uint64_t>(lx + kOff) & kMask) << 42) |
         ((static_cast<std::uint64_t>(ly + kOff) & kMask) << 21) |
         (static_cast<std::uint64_t>(lz + kOff) & kMask);
}
inline openvdb::Coord key_to_origin(std::uint64_t key) {
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  constexpr int kOff = 1 << 20;
  const int lx = static_cast<int>((key >> 42) & kMask) - kOff;
  const int ly = static_cast<int>((key >> 21) & kMask) - kOff;
  const int lz = static_cast<int>(key & kMask) - kOff;
  return openvdb::Coord(lx * 8, ly * 8, lz * 8);
}

}  // namespace rgbdflow::vdb
