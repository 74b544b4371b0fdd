// Absolute trajectory composition (eq. 11) and the voxel cloud accumulator.
#include "rgbdflow/trajectory/absolute_trajectory.hpp"

#include <cmath>

namespace rgbdflow::mapping {

void AbsoluteTrajectory::add_depth_pose(std::uint64_t seq, double stamp_s,
                                        const Eigen::Isometry3d& T_world_camera) {
  depth_[seq] = {stamp_s, T_world_camera};
}

void AbsoluteTrajectory::add_keyframe(std::uint64_t seq, const Eigen::Isometry3d& T_sfm_camera,
                                      const std::string& chain) {
  keyframes_[seq] = {T_sfm_camera, chain};
}

void AbsoluteTrajectory::set_registration(std::uint64_t seq, const std::string& chain,
                                          const SfmToWorld& sfm_to_world) {
  registrations_[chain] = sfm_to_world;
  if (!registered_upto_ || seq > *registered_upto_) registered_upto_ = seq;
}

bool AbsoluteTrajectory::usable(std::uint64_t k) const {
  const auto it = keyframes_.find(k);
  return it != keyframes_.end() && depth_.count(k) != 0 && registrations_.count(it->second.chain) != 0;
}

Eigen::Isometry3d AbsoluteTrajectory::world_pose_of_keyframe(std::uint64_t k) const {
  const Keyframe& kf = keyframes_.at(k);
  return registrations_.at(kf.chain).pose(kf.T_sfm_camera) * T_sfmcam_camera_;
}

TrajectorySample AbsoluteTrajectory::compose(std::uint64_t seq) const {
  const auto& [stamp, T_icp_i] = depth_.at(seq);
  TrajectorySample s{seq, stamp, T_icp_i, "icp"};
  if (options_.mode == TrajectoryOptions::Mode::kIcp || registrations_.empty() || keyframes_.empty())
    return s;
  // Anchor: the latest registered keyframe at or before this frame, else the first after it.
  std::optional<std::uint64_t> anchor, next;
  const auto after = keyframes_.upper_bound(seq);
  for (auto b = std::make_reverse_iterator(after); b != keyframes_.rend(); ++b) {
    if (usable(b->first)) {
      anchor = b->first;
      break;
    }
  }
  for (auto it = after; it != keyframes_.end(); ++it) {
    if (usable(it->first)) {
      next = it->first;
      break;
    }
  }
  if (!anchor) {
    if (!next) return s;
    anchor = next;
    next.reset();
  }
  // Eq. 11: the keyframe's scaled, registered SFM pose, then the depth motion from
  // the keyframe to this frame (T_icp_k^-1 * T_icp_i).
  const Eigen::Isometry3d T_world_k = world_pose_of_keyframe(*anchor);
  const auto& [stamp_k, T_icp_k] = depth_.at(*anchor);
  const Eigen::Isometry3d T_k_i = T_icp_k.inverse() * T_icp_i;
  s.T_world_camera = T_world_k * T_k_i;
  s.source = "sfm:" + std::to_string(*anchor);
  if (options_.between != TrajectoryOptions::Between::kBracket || !next || seq == *anchor) return s;
  // Bracketed: G (in keyframe k's frame) takes the ICP motion k -> k' onto the SFM one;
  // frame i gets the share a = (t_i - t_k) / (t_k' - t_k) of it, G^a * T_k_i.
  const auto& [stamp_n, T_icp_n] = depth_.at(*next);
  const Eigen::Isometry3d S = T_world_k.inverse() * world_pose_of_keyframe(*next);  // SFM k -> k'
  const Eigen::Isometry3d B = T_icp_k.inverse() * T_icp_n;                          // ICP k -> k'
  const Eigen::Isometry3d G = S * B.inverse();
  const double a = stamp_n > stamp_k
                       ? (stamp - stamp_k) / (stamp_n - stamp_k)
                       : static_cast<double>(seq - *anchor) / static_cast<double>(*next - *anchor);
  Eigen::Isometry3d Ga = Eigen::Isometry3d::Identity();
  Ga.linear() = Eigen::Quaterniond::Identity().slerp(a, Eigen::Quaterniond(G.linear())).toRotationMatrix();
  Ga.translation() = a * G.translation();
  s.T_world_camera = T_world_k * (Ga * T_k_i);
  s.T_world_camera.linear() = Eigen::Quaterniond(s.T_world_camera.linear()).normalized().toRotationMatrix();
  s.source.append(1, '-').append(std::to_string(*next));
  return s;
}

const SfmToWorld* AbsoluteTrajectory::registration(const std::string& chain) const {
  const auto it = registrations_.find(chain);
  return it == registrations_.end() ? nullptr : &it->second;
}

std::optional<Eigen::Isometry3d> AbsoluteTrajectory::pose_of(std::uint64_t seq) const {
  if (!depth_.count(seq)) return std::nullopt;
  return compose(seq).T_world_camera;
}

std::vector<TrajectorySample> AbsoluteTrajectory::recompose_all() const {
  std::vector<TrajectorySample> out;
  out.reserve(depth_.size());
  for (const auto& kv : depth_) out.push_back(compose(kv.first));
  return out;
}

std::vector<TrajectorySample> AbsoluteTrajectory::take_ready(bool flush) {
  std::vector<TrajectorySample> out;
  if (depth_.empty()) return out;
  const std::uint64_t newest = depth_.rbegin()->first;
  auto it = emitted_upto_ ? depth_.upper_bound(*emitted_upto_) : depth_.begin();
  for (; it != depth_.end(); ++it) {
    const std::uint64_t seq = it->first;
    const bool ready = flush || options_.mode == TrajectoryOptions::Mode::kIcp ||
                       (registered_upto_ && seq <= *registered_upto_) ||
                       newest - seq >= static_cast<std::uint64_t>(std::max(0, options_.max_lag_frames));
    if (!ready) break;
    out.push_back(compose(seq));
    emitted_upto_ = seq;
  }
  return out;
}

void VoxelCloud::add(const Eigen::Vector3d& p, const std::array<std::uint8_t, 3>* rgb) {
  if (!p.allFinite()) return;
  const auto q = [&](double v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / voxel_m_)) + (1 << 20)) &
           0x1FFFFF;
  };
  const std::uint64_t key = (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
  Cell& c = cells_[key];
  c.sum += p;
  if (rgb) c.rgb += Eigen::Vector3d((*rgb)[0], (*rgb)[1], (*rgb)[2]);
  ++c.n;
}

void VoxelCloud::points(std::vector<Eigen::Vector3f>& xyz,
                        std::vector<std::array<std::uint8_t, 3>>& rgb) const {
  xyz.clear();
  rgb.clear();
  xyz.reserve(cells_.size());
  rgb.reserve(cells_.size());
  for (const auto& [key, c] : cells_) {
    xyz.push_back((c.sum / c.n).cast<float>());
    const Eigen::Vector3d m = c.rgb / c.n;
    rgb.push_back({static_cast<std::uint8_t>(std::lround(m.x())),
                   static_cast<std::uint8_t>(std::lround(m.y())),
                   static_cast<std::uint8_t>(std::lround(m.z()))});
  }
}

}  // namespace rgbdflow::mapping
