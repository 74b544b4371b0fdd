// Absolute trajectory composition (eq. 11) and the voxel cloud accumulator.
#include "rgbdflow/trajectory/absolute_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace rgbdflow::mapping {

namespace {

// Frame i between vertices k and k' (world poses W_k, W_k', tracked poses D_k, D_k', D_i):
// G (in k's frame) takes the tracked motion k -> k' onto W_k^-1 W_k'; frame i gets the
// share a = (t_i - t_k) / (t_k' - t_k) of it, W_k G^a D_k^-1 D_i.
Eigen::Isometry3d bracket(const Eigen::Isometry3d& W_k, const Eigen::Isometry3d& W_n,
                          const Eigen::Isometry3d& D_k, const Eigen::Isometry3d& D_n,
                          const Eigen::Isometry3d& D_i, double a) {
  const Eigen::Isometry3d T_k_i = D_k.inverse() * D_i;
  const Eigen::Isometry3d S = W_k.inverse() * W_n;  // solved k -> k'
  const Eigen::Isometry3d B = D_k.inverse() * D_n;  // tracked k -> k'
  const Eigen::Isometry3d G = S * B.inverse();
  Eigen::Isometry3d Ga = Eigen::Isometry3d::Identity();
  Ga.linear() = Eigen::Quaterniond::Identity().slerp(a, Eigen::Quaterniond(G.linear())).toRotationMatrix();
  Ga.translation() = a * G.translation();
  Eigen::Isometry3d out = W_k * (Ga * T_k_i);
  out.linear() = Eigen::Quaterniond(out.linear()).normalized().toRotationMatrix();
  return out;
}

double share(double stamp, double stamp_k, double stamp_n, std::uint64_t seq, std::uint64_t k,
             std::uint64_t n) {
  return stamp_n > stamp_k ? (stamp - stamp_k) / (stamp_n - stamp_k)
                           : static_cast<double>(seq - k) / static_cast<double>(n - k);
}

Information6d isotropic(double sigma_rad, double sigma_m) {
  Information6d info = Information6d::Zero();
  info.diagonal() << Eigen::Vector3d::Constant(1 / (sigma_rad * sigma_rad)),
      Eigen::Vector3d::Constant(1 / (sigma_m * sigma_m));
  return info;
}

}  // namespace

std::string FinalReport::summary() const {
  if (!graph) return "final trajectory: eq. 11 with the final registrations";
  std::string s = "final trajectory: pose graph of " + std::to_string(vertices) + " keyframes (";
  bool first = true;
  for (const auto& [kind, n] : result.edges_by_kind) {
    s += (first ? "" : ", ") + kind + " edges " + std::to_string(n.first) + ", " + std::to_string(n.second) +
         " down-weighted";
    first = false;
  }
  s += "; " + std::to_string(depth_frames_with_information) +
       " frames with ICP information): " + result.status;
  return s;
}

void AbsoluteTrajectory::add_depth_information(std::uint64_t seq, const Information6d& information,
                                               int inliers) {
  if (inliers > 0 && information.allFinite() && information.trace() > 0)
    depth_info_[seq] = information / static_cast<double>(inliers);
}

Information6d AbsoluteTrajectory::frame_information(std::uint64_t seq, bool* measured) const {
  const double s2 = options_.depth_sigma_m * options_.depth_sigma_m;
  if (const auto it = depth_info_.find(seq); it != depth_info_.end()) {
    *measured = true;
    return it->second / s2;
  }
  *measured = false;
  return isotropic(options_.depth_sigma_m, options_.depth_sigma_m);  // rotation: sigma per metre of range
}

std::vector<TrajectorySample> AbsoluteTrajectory::recompose_final(FinalReport* report) const {
  FinalReport local;
  FinalReport& rep = report ? *report : local;
  rep = {};
  if (options_.final_mode == TrajectoryOptions::Final::kEq11 ||
      options_.mode == TrajectoryOptions::Mode::kIcp || depth_.empty())
    return recompose_all();
  rep.graph = true;
  // Vertices: every graph_keyframe_frames-th frame, the last frame, the registered SFM keyframes.
  std::set<std::uint64_t> vertices;
  const auto every = static_cast<std::uint64_t>(std::max(1, options_.graph_keyframe_frames));
  const std::uint64_t first = depth_.begin()->first;
  for (const auto& kv : depth_)
    if ((kv.first - first) % every == 0) vertices.insert(kv.first);
  vertices.insert(depth_.rbegin()->first);
  std::map<std::string, std::vector<std::uint64_t>> chains;  // chain -> its usable keyframes in order
  for (const auto& [k, kf] : keyframes_) {
    if (!usable(k)) continue;
    vertices.insert(k);
    chains[kf.chain].push_back(k);
  }
  PoseGraph graph;
  for (const std::uint64_t v : vertices) graph.add_vertex(v, depth_.at(v).second, v == first);
  // Depth edges: the tracked motion between consecutive vertices, its covariance
  // composed from the frames' ICP information.
  for (auto a = vertices.begin(), b = std::next(a); b != vertices.end(); ++a, ++b) {
    MotionCovariance cov;
    auto prev = depth_.find(*a);
    for (auto it = std::next(prev); it != depth_.end() && it->first <= *b; prev = it++) {
      bool measured = false;
      const Information6d info = frame_information(it->first, &measured);
      rep.depth_frames_with_information += measured ? 1 : 0;
      cov.append(prev->second.second.inverse() * it->second.second, info);
    }
    graph.add_edge(
        {*a, *b, depth_.at(*a).second.inverse() * depth_.at(*b).second, cov.information(), "depth", false});
  }
  // Colour edges: consecutive registered keyframes of a chain (scaled SFM motion).
  const Information6d colour = isotropic(options_.colour_sigma_deg * M_PI / 180, options_.colour_sigma_m);
  for (const auto& [chain, ks] : chains) {
    for (std::size_t i = 1; i < ks.size(); ++i)
      graph.add_edge({ks[i - 1], ks[i],
                      world_pose_of_keyframe(ks[i - 1]).inverse() * world_pose_of_keyframe(ks[i]), colour,
                      "colour", true});
    if (options_.registration_edges)
      for (std::size_t i = 1; i < ks.size(); ++i)
        graph.add_edge({ks[0], ks[i], world_pose_of_keyframe(ks[0]).inverse() * world_pose_of_keyframe(ks[i]),
                        colour, "registration", true});
  }
  rep.vertices = static_cast<int>(vertices.size());
  rep.result = graph.solve(options_.graph);
  // Every frame: the tracked motion from the vertex before it, bracketed towards the next.
  std::vector<TrajectorySample> out;
  out.reserve(depth_.size());
  for (const auto& [seq, sd] : depth_) {
    const auto next = vertices.lower_bound(seq);
    TrajectorySample s{seq, sd.first, sd.second, "graph"};
    if (next != vertices.end() && *next == seq) {
      s.T_world_camera = graph.pose(seq);
      s.source = "graph:" + std::to_string(seq);
    } else if (next != vertices.end() && next != vertices.begin()) {
      const std::uint64_t k = *std::prev(next), n = *next;
      const auto& [stamp_k, D_k] = depth_.at(k);
      const auto& [stamp_n, D_n] = depth_.at(n);
      s.T_world_camera = bracket(graph.pose(k), graph.pose(n), D_k, D_n, sd.second,
                                 share(sd.first, stamp_k, stamp_n, seq, k, n));
      s.source = "graph:" + std::to_string(k) + "-" + std::to_string(n);
    }
    out.push_back(s);
  }
  return out;
}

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
  // Bracketed: the discrepancy between the ICP and the SFM motion k -> k' spread in time.
  const auto& [stamp_n, T_icp_n] = depth_.at(*next);
  s.T_world_camera = bracket(T_world_k, world_pose_of_keyframe(*next), T_icp_k, T_icp_n, T_icp_i,
                             share(stamp, stamp_k, stamp_n, seq, *anchor, *next));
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
