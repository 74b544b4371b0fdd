// Accumulates tie points of many keyframe pairs in one metric frame (the depth
// trajectory's world), so the global scale and the rigid transform use many points.
// Shared by the pauta node and the mapping benchmark.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::mapping {

struct TieBatch {
  std::uint64_t key = 0;               ///< e.g. the current keyframe's seq
  std::vector<Eigen::Vector3d> sfm;    ///< SFM frame
  std::vector<Eigen::Vector3d> depth;  ///< metric, world frame
};

/// The last `window` batches (0 = all of them).
class TieWindow {
 public:
  explicit TieWindow(int window = 0) : window_(window) {}
  void add(TieBatch batch);
  [[nodiscard]] std::size_t batches() const { return batches_.size(); }
  [[nodiscard]] std::size_t points() const;
  /// All points of the window, concatenated in arrival order.
  void gather(std::vector<Eigen::Vector3d>& sfm, std::vector<Eigen::Vector3d>& depth) const;

 private:
  int window_;
  std::deque<TieBatch> batches_;
};

/// Poses by sequence number (e.g. the ICP trajectory), for frames that arrive later.
class PoseBook {
 public:
  void add(std::uint64_t seq, const Eigen::Isometry3d& T_world_camera) { poses_[seq] = T_world_camera; }
  [[nodiscard]] std::optional<Eigen::Isometry3d> find(std::uint64_t seq) const;
  [[nodiscard]] bool empty() const { return poses_.empty(); }
  [[nodiscard]] std::uint64_t last_seq() const { return poses_.empty() ? 0 : poses_.rbegin()->first; }
  [[nodiscard]] const std::map<std::uint64_t, Eigen::Isometry3d>& all() const { return poses_; }

 private:
  std::map<std::uint64_t, Eigen::Isometry3d> poses_;
};

/// Eq. 2: points of a camera frame into the world frame.
std::vector<Eigen::Vector3d> transform_points(const Eigen::Isometry3d& T_world_camera,
                                              const std::vector<Eigen::Vector3d>& points);

}  // namespace rgbdflow::mapping
