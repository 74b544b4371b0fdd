// Tie-point window and pose book.
#include "pauta/algo/tie_window.hpp"

namespace rgbdflow::mapping {

void TieWindow::add(TieBatch batch) {
  batches_.push_back(std::move(batch));
  while (window_ > 0 && batches_.size() > static_cast<std::size_t>(window_)) batches_.pop_front();
}

std::size_t TieWindow::points() const {
  std::size_t n = 0;
  for (const auto& b : batches_) n += b.sfm.size();
  return n;
}

void TieWindow::gather(std::vector<Eigen::Vector3d>& sfm, std::vector<Eigen::Vector3d>& depth) const {
  sfm.clear();
  depth.clear();
  sfm.reserve(points());
  depth.reserve(points());
  for (const auto& b : batches_) {
    sfm.insert(sfm.end(), b.sfm.begin(), b.sfm.end());
    depth.insert(depth.end(), b.depth.begin(), b.depth.end());
  }
}

std::optional<Eigen::Isometry3d> PoseBook::find(std::uint64_t seq) const {
  const auto it = poses_.find(seq);
  if (it == poses_.end()) return std::nullopt;
  return it->second;
}

std::vector<Eigen::Vector3d> transform_points(const Eigen::Isometry3d& T_world_camera,
                                              const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(T_world_camera * p);
  return out;
}

}  // namespace rgbdflow::mapping
