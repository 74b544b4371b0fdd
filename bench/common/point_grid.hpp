// Nearest-point queries within a search radius on a uniform hash grid, for the
// benchmarks that compare point sets and meshes (bench_stereo, bench_mapping_accuracy).
// Header-only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace rgbdflow::bench {

/// Uniform hash grid for nearest-point queries with a search radius.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& pts, double cell) : pts_(pts), cell_(cell) {
    for (std::size_t i = 0; i < pts_.size(); ++i)
      cells_[key(cell_of(pts_[i]))].push_back(static_cast<int>(i));
  }
  /// Index of the nearest point within max_r, or -1; *dist its distance.
  int nearest(const Eigen::Vector3d& q, double max_r, double* dist) const {
    const Eigen::Vector3i c = cell_of(q);
    int best = -1;
    double bd2 = max_r * max_r;
    const int rings = static_cast<int>(std::ceil(max_r / cell_));
    for (int k = 0; k <= rings; ++k) {
      if (best >= 0 && std::sqrt(bd2) <= (k - 1) * cell_) break;  // unvisited rings are farther
      for (int x = -k; x <= k; ++x)
        for (int y = -k; y <= k; ++y)
          for (int z = -k; z <= k; ++z) {
            if (std::max({std::abs(x), std::abs(y), std::abs(z)}) != k) continue;
            const auto it = cells_.find(key(c + Eigen::Vector3i(x, y, z)));
            if (it == cells_.end()) continue;
            for (int i : it->second) {
              const double d2 = (pts_[static_cast<std::size_t>(i)] - q).squaredNorm();
              if (d2 < bd2) {
                bd2 = d2;
                best = i;
              }
            }
          }
    }
    if (dist) *dist = std::sqrt(bd2);
    return best;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + (1 << 20)) << 42) |
           (static_cast<std::uint64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(c.z() + (1 << 20));
  }
  const std::vector<Eigen::Vector3d>& pts_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

}  // namespace rgbdflow::bench
