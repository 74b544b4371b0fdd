// Absolute trajectory composition (eq. 11) and the voxel cloud accumulator.
#include "rgbdflow/trajectory/absolute_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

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

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string FinalReport::gt_summary() const {
  std::string s;
  for (const auto& [kind, e] : gt_edge_errors) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s%s (%zu): translation median %.1f mm, 90 %% %.1f mm; rotation median %.3f deg, 90 %% "
                  "%.3f deg",
                  s.empty() ? "against the ground truth: " : "; ", kind.c_str(), e.translation_m.size(),
                  quantile(e.translation_m, 0.5) * 1e3, quantile(e.translation_m, 0.9) * 1e3,
                  quantile(e.rotation_deg, 0.5), quantile(e.rotation_deg, 0.9));
    s += buf;
    if (!e.rotation_nees.empty()) {
      double sum = 0;
      for (const double x : e.rotation_nees) sum += x;
      std::snprintf(buf, sizeof buf, ", rotation error / its sigma squared per axis: mean %.3f, median %.3f",
                    sum / static_cast<double>(e.rotation_nees.size()), quantile(e.rotation_nees, 0.5));
      s += buf;
    }
  }
  return s;
}

std::string FinalReport::summary() const {
  if (!graph) return "final trajectory: eq. 11 with the final registrations";
  std::string s = "final trajectory: pose graph of " + std::to_string(vertices) + " keyframes (";
  bool first = true;
  for (const auto& [kind, n] : result.edges_by_kind) {
    s += (first ? "" : ", ") + kind + " edges " + std::to_string(n.first) + ", " + std::to_string(n.second) +
         " down-weighted";
    first = false;
  }
  char share_text[32];
  std::snprintf(share_text, sizeof share_text, "%.3f", depth_weakest_share);
  s += "; " + std::to_string(depth_frames_with_information) + " ICP alignments in the depth edges; " +
       std::to_string(loop_edges) + " loop edges (" + std::to_string(loop_edges_refused) +
       " refused by the gate); " + std::to_string(feature_edges) + " feature edges (" +
       std::to_string(feature_edges_refused) + " refused by the gate, " +
       std::to_string(feature_edges_depth_observed) + " left out where depth observes every direction; " +
       std::to_string(depth_weak_alignments) + " ICP alignments degenerate, weakest translation share " +
       share_text + "); colour edges " + std::to_string(colour_edges_used) + " used, " +
       std::to_string(colour_edges_refused) + " refused by the depth consistency gate, " +
       std::to_string(chains_refused) + " chains refused" +
       (colour_rotations_from_gt > 0 ? "; diagnostic: " + std::to_string(colour_rotations_from_gt) +
                                           " colour edge rotations taken from the ground truth"
                                     : std::string()) +
       "): " + result.status;
  if (!result.sigma_factors.empty()) {
    s += "; colour sigmas from the residuals (factor on colour_sigma, redundancy):";
    for (const auto& [group, f] : result.sigma_factors) {
      char buf[96];
      std::snprintf(buf, sizeof buf, " %s %.3g (%.1f)", group.c_str(), f.first, f.second);
      s += buf;
    }
  }
  if (!gt_edge_errors.empty()) s += "; " + gt_summary();
  return s;
}

void AbsoluteTrajectory::add_depth_information(std::uint64_t seq, const Information6d& information,
                                               int inliers, std::uint64_t measured_from) {
  if (!(inliers > 0 && information.allFinite() && information.trace() > 0)) return;
  DepthInfo d{information / static_cast<double>(inliers),
              measured_from < seq ? measured_from : RelativePose::kSameAsRef};
  // The translation block's eigenvalues as shares of its trace; those below
  // degenerate_share are the alignment's weak directions.
  const Eigen::Matrix3d M = d.per_inlier.bottomRightCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (M + M.transpose()));
  const double trace = M.trace();
  for (int k = 0; k < 3; ++k) {
    const double share = trace > 0 ? eig.eigenvalues()(k) / trace : 0;
    d.weakest_share = std::min(d.weakest_share, share);
    if (share < options_.degenerate_share)
      d.weak += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
  }
  depth_info_[seq] = d;
}

bool AbsoluteTrajectory::add_loop(std::uint64_t ref_seq, std::uint64_t cur_seq,
                                  const Eigen::Isometry3d& T_ref_cur, const Information6d& information,
                                  int inliers) {
  if (ref_seq >= cur_seq || inliers <= 0 || !information.allFinite() || !(information.trace() > 0))
    return false;
  loops_[{ref_seq, cur_seq}] = {T_ref_cur, information / static_cast<double>(inliers)};
  return true;
}

bool AbsoluteTrajectory::add_feature_motion(std::uint64_t ref_seq, std::uint64_t cur_seq,
                                            const Eigen::Isometry3d& T_ref_cur,
                                            const Information6d& information, int inliers, double rms_m) {
  if (ref_seq >= cur_seq || inliers <= 0 || !information.allFinite() || !(information.trace() > 0))
    return false;
  // Translation only: the marginal of one pair's information (the inverse of the
  // translation block of its covariance), at max(rms, depth_sigma_m); stored like the
  // other per-inlier informations, which the solve divides by depth_sigma_m^2.
  const Information6d per_pair = information / static_cast<double>(inliers);
  const Eigen::Matrix3d cov_t = invert_symmetric(per_pair, 1e-12).bottomRightCorner<3, 3>();
  const double sigma = std::max(rms_m, options_.depth_sigma_m);
  Information6d stored = Information6d::Zero();
  stored.bottomRightCorner<3, 3>() =
      cov_t.inverse() * (options_.depth_sigma_m * options_.depth_sigma_m / (sigma * sigma));
  if (!stored.allFinite()) return false;
  features_[{ref_seq, cur_seq}] = {T_ref_cur, stored};
  return true;
}

void AbsoluteTrajectory::add_depth_motion(const RelativePose& r) {
  if (r.valid && !r.up_to_scale)
    add_depth_information(r.cur_seq, r.information, r.inliers, r.measured_from_seq);
}

AbsoluteTrajectory::DepthStep AbsoluteTrajectory::depth_step(std::uint64_t seq) const {
  const auto it = depth_.find(seq);
  DepthStep st;
  st.from = std::prev(it)->first;  // callers never ask for the first frame
  const double s2 = options_.depth_sigma_m * options_.depth_sigma_m;
  const auto info = depth_info_.find(seq);
  if (info == depth_info_.end()) {
    st.information = isotropic(options_.depth_sigma_m, options_.depth_sigma_m);  // rotation: sigma per metre
    return st;
  }
  st.measured = true;
  st.information = info->second.per_inlier / s2;  // of T_prev_cur
  const std::uint64_t m = info->second.measured_from;
  if (m != RelativePose::kSameAsRef && m < st.from && depth_.count(m) != 0) {
    // Back in the keyframe's frame, where it was measured: T_prev_cur = T_prev_m T_m_cur
    // with T_prev_m known, Lambda_m = Ad(T_prev_m)^T Lambda_prev Ad(T_prev_m).
    const Eigen::Matrix<double, 6, 6> Ad = adjoint(depth_.at(st.from).second.inverse() * depth_.at(m).second);
    st.information = Ad.transpose() * st.information * Ad;
    st.from = m;
  }
  return st;
}

AbsoluteTrajectory::Tracked AbsoluteTrajectory::tracked_chained(std::uint64_t a, std::uint64_t b) const {
  Tracked out;
  MotionCovariance cov;
  auto prev = depth_.find(a);
  const double s2 = options_.depth_sigma_m * options_.depth_sigma_m;
  for (auto it = std::next(prev); it != depth_.end() && it->first <= b; prev = it++) {
    const auto info = depth_info_.find(it->first);
    cov.append(prev->second.second.inverse() * it->second.second,
               info != depth_info_.end() ? Information6d(info->second.per_inlier / s2)
                                         : isotropic(options_.depth_sigma_m, options_.depth_sigma_m));
  }
  out.T_a_b = cov.motion();
  out.covariance = cov.covariance();
  return out;
}

Eigen::Matrix3d AbsoluteTrajectory::degenerate_translation(std::uint64_t a, std::uint64_t b) const {
  const double share = options_.degenerate_share;
  if (share >= 1) return Eigen::Matrix3d::Identity();
  if (share <= 0) return Eigen::Matrix3d::Zero();
  // Every alignment's degenerate directions as unit projectors in frame a, summed; the
  // directions at least half an alignment's worth degenerate span the result (nearly
  // parallel weak axes of consecutive frames add up to one direction, not three).
  Eigen::Matrix3d weak = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d R_a_world = depth_.at(a).second.linear().transpose();
  auto prev = depth_.find(a);
  for (auto it = std::next(prev); it != depth_.end() && it->first <= b; prev = it++) {
    const auto info = depth_info_.find(it->first);
    if (info == depth_info_.end()) return Eigen::Matrix3d::Identity();  // not measured: nothing observed
    const std::uint64_t m = info->second.measured_from;
    const std::uint64_t ref = m != RelativePose::kSameAsRef && depth_.count(m) ? m : prev->first;
    const Eigen::Matrix3d R = R_a_world * depth_.at(ref).second.linear();  // the measurement's frame -> a
    weak += R * info->second.weak * R.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(weak);
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k)
    if (eig.eigenvalues()(k) >= 0.5) P += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
  return P;
}

AbsoluteTrajectory::Tracked AbsoluteTrajectory::gate_bound(std::uint64_t a, std::uint64_t b,
                                                           const Eigen::Matrix3d& P) const {
  Tracked out = tracked_chained(a, b);
  // Along a degenerate direction depth tracking cannot vouch for or against another
  // motion (a corridor's keyframe aligned one door spacing off looks like any other):
  // the bound leaves it open.
  out.covariance.bottomRightCorner<3, 3>() += kOpenVariance_m2 * P;
  return out;
}

AbsoluteTrajectory::Tracked AbsoluteTrajectory::tracked(std::uint64_t a, std::uint64_t b) const {
  Tracked out;
  const Eigen::Isometry3d& D_a = depth_.at(a).second;
  out.T_a_b = D_a.inverse() * depth_.at(b).second;
  // Walk both chains of measurements back to the frame they share (each step goes to an
  // earlier frame, so both end at the first frame at the latest).
  std::vector<std::pair<std::uint64_t, DepthStep>> chain_a, chain_b;
  std::uint64_t pa = a, pb = b;
  const auto back = [this](std::uint64_t& p, std::vector<std::pair<std::uint64_t, DepthStep>>& chain) {
    chain.emplace_back(p, depth_step(p));
    p = chain.back().second.from;
  };
  while (pa != pb) pa > pb ? back(pa, chain_a) : back(pb, chain_b);
  const std::uint64_t shared = pa;
  const auto covariance = [&](const std::vector<std::pair<std::uint64_t, DepthStep>>& chain) {
    MotionCovariance cov;  // in the shared frame, composed from it outwards
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      out.measured += it->second.measured ? 1 : 0;
      cov.append(depth_.at(it->second.from).second.inverse() * depth_.at(it->first).second,
                 it->second.information);
    }
    return cov.covariance();
  };
  // T_a_b = T_s_a^-1 T_s_b: first order, xi_ab = Ad(T_a_s) (xi_b - xi_a).
  const Eigen::Matrix<double, 6, 6> Ad = adjoint(D_a.inverse() * depth_.at(shared).second);
  out.covariance = Ad * (covariance(chain_a) + covariance(chain_b)) * Ad.transpose();
  return out;
}

std::vector<TrajectorySample> AbsoluteTrajectory::recompose_final(FinalReport* report) const {
  FinalReport local;
  FinalReport& rep = report ? *report : local;
  rep = {};
  if (options_.final_mode == TrajectoryOptions::Final::kEq11 ||
      options_.mode == TrajectoryOptions::Mode::kIcp || depth_.empty())
    return recompose_all();
  return solve_graph(0, kAll, rep);
}

namespace {

// Discrepancy of a measured motion Z_c with the tracked one Z_d in the pose graph's
// residual convention (rotation 2 vec(q_c q_d^-1), translation t_c - t_d, `from` frame).
Eigen::Matrix<double, 6, 1> discrepancy(const Eigen::Isometry3d& Z_c, const Eigen::Isometry3d& Z_d) {
  Eigen::Quaterniond dq = Eigen::Quaterniond(Z_c.linear()) * Eigen::Quaterniond(Z_d.linear()).conjugate();
  if (dq.w() < 0) dq.coeffs() *= -1;
  Eigen::Matrix<double, 6, 1> r;
  r << 2 * dq.vec(), Z_c.translation() - Z_d.translation();
  return r;
}

}  // namespace

std::vector<TrajectorySample> AbsoluteTrajectory::solve_graph(std::uint64_t from, std::uint64_t upto,
                                                              FinalReport& rep) const {
  rep = {};
  rep.graph = true;
  std::vector<TrajectorySample> out;
  const auto end = depth_.upper_bound(upto);
  if (depth_.begin() == end) return out;
  // Vertices: every graph_keyframe_frames-th frame, the last frame, the registered SFM keyframes.
  std::set<std::uint64_t> vertices;
  const auto every = static_cast<std::uint64_t>(std::max(1, options_.graph_keyframe_frames));
  const std::uint64_t first = depth_.begin()->first;
  for (auto it = depth_.begin(); it != end; ++it)
    if ((it->first - first) % every == 0) vertices.insert(it->first);
  vertices.insert(std::prev(end)->first);
  // The keyframes frames were aligned to: with them as vertices, a depth edge spans a
  // few alignments. Consecutive edges can share one (two vertices aligned to the same
  // keyframe: K -> v and v -> v' both contain v's); the graph treats them as independent.
  for (const auto& [seq, info] : depth_info_)
    if (seq <= upto && info.measured_from != RelativePose::kSameAsRef &&
        depth_.count(info.measured_from) != 0)
      vertices.insert(info.measured_from);
  std::map<std::string, std::vector<std::uint64_t>> chains;  // chain -> its usable keyframes in order
  for (const auto& [k, kf] : keyframes_) {
    if (k > upto) break;
    if (!usable(k, upto)) continue;
    vertices.insert(k);
    chains[kf.chain].push_back(k);
  }
  // Loop edges: in the final graph; in a streaming solve only with streaming_loops (or
  // when nothing has been emitted yet, i.e. the same solve as the final one).
  const bool final_graph = from == 0 && upto == kAll;
  const bool loops = options_.streaming_loops || final_graph;
  for (const auto& [ends, loop] : loops_)  // both ends of a loop closure up to `upto`
    if (loops && ends.second <= upto && depth_.count(ends.first) && depth_.count(ends.second)) {
      vertices.insert(ends.first);
      vertices.insert(ends.second);
    }
  for (auto it = depth_info_.begin(); it != depth_info_.end() && it->first <= upto; ++it) {
    rep.depth_weakest_share = std::min(rep.depth_weakest_share, it->second.weakest_share);
    rep.depth_weak_alignments += it->second.weakest_share < options_.degenerate_share ? 1 : 0;
  }
  // Feature motions up to `upto`, on the translation directions depth tracking leaves
  // degenerate between their frames (none: left out, and their frames are no vertices).
  struct FeatureEdge {
    std::uint64_t a, b;
    Loop weak;          ///< its translation information on P only
    Eigen::Matrix3d P;  ///< degenerate_translation(a, b), for the gate
  };
  std::vector<FeatureEdge> features;
  for (const auto& [ends, f] : features_) {
    if (ends.second > upto || !depth_.count(ends.first) || !depth_.count(ends.second)) continue;
    const Eigen::Matrix3d P = degenerate_translation(ends.first, ends.second);
    if (P.isZero()) {
      ++rep.feature_edges_depth_observed;
      continue;
    }
    Loop weak = f;
    weak.information.bottomRightCorner<3, 3>() = P * f.information.bottomRightCorner<3, 3>() * P;
    features.push_back({ends.first, ends.second, weak, P});
    vertices.insert(ends.first);
    vertices.insert(ends.second);
  }
  PoseGraph graph;
  for (const std::uint64_t v : vertices) graph.add_vertex(v, depth_.at(v).second, v == first);
  for (auto a = vertices.begin(), b = std::next(a); b != vertices.end(); ++a, ++b) {
    const Tracked d = tracked(*a, *b);
    rep.depth_frames_with_information += d.measured;
    graph.add_edge({*a, *b, d.T_a_b, invert_symmetric(d.covariance, 1e-300), "depth", false});
  }
  // Colour edges: consecutive registered keyframes of a chain (scaled SFM motion), each
  // checked against the tracked motion over the same frames.
  const double sr = options_.colour_sigma_deg * M_PI / 180, st = options_.colour_sigma_m;
  const Information6d colour = isotropic(sr, st);
  Eigen::Matrix<double, 6, 6> colour_cov = Eigen::Matrix<double, 6, 6>::Zero();
  colour_cov.diagonal() << Eigen::Vector3d::Constant(sr * sr), Eigen::Vector3d::Constant(st * st);
  const Eigen::Matrix3d colour_rotation_cov = colour_cov.topLeftCorner<3, 3>();
  const bool gate = options_.colour_gate_p > 0;
  const double edge_limit = gate ? chi_square_quantile(6, options_.colour_gate_p) : 0;
  char buf[256];
  const auto gt_check = [&](const std::string& kind, std::uint64_t a, std::uint64_t b,
                            const Eigen::Isometry3d& T_a_b, const Eigen::Matrix3d* rotation_cov = nullptr) {
    const auto ga = gt_.find(a), gb = gt_.find(b);
    if (upto != kAll || ga == gt_.end() || gb == gt_.end()) return;
    const Eigen::Isometry3d d = (ga->second.inverse() * gb->second).inverse() * T_a_b;
    auto& e = rep.gt_edge_errors[kind];
    e.translation_m.push_back(d.translation().norm());
    const Eigen::AngleAxisd err(d.linear());
    e.rotation_deg.push_back(err.angle() * 180 / M_PI);
    if (rotation_cov != nullptr) {
      const Eigen::Vector3d w = err.axis() * err.angle();
      const auto ldlt = rotation_cov->ldlt();
      if (ldlt.info() == Eigen::Success && ldlt.isPositive())
        e.rotation_nees.push_back(w.dot(ldlt.solve(w)) / 3);
    }
  };
  for (const auto& [chain, ks] : chains) {
    std::vector<PoseGraphEdge> edges;
    double sum_d2 = 0;
    double scale_num = 0, scale_den = 0;  // depth's view of the chain's scale, Eq. (s)
    for (std::size_t i = 1; i < ks.size(); ++i) {
      const std::uint64_t a = ks[i - 1], b = ks[i];
      Eigen::Isometry3d Z_c = world_pose_of_keyframe(a, upto).inverse() * world_pose_of_keyframe(b, upto);
      if (options_.diagnostic_gt_colour_rotation) {  // a diagnostic, counted in the report
        const auto ga = gt_.find(a), gb = gt_.find(b);
        if (ga != gt_.end() && gb != gt_.end()) {
          Z_c.linear() = (ga->second.inverse() * gb->second).linear();
          ++rep.colour_rotations_from_gt;
        }
      }
      const Eigen::Matrix3d P = degenerate_translation(a, b);
      if (gate) {
        const Tracked cov = gate_bound(a, b, P);
        const Eigen::Matrix<double, 6, 1> r = discrepancy(Z_c, cov.T_a_b);
        const double d2 = r.dot((cov.covariance + colour_cov).ldlt().solve(r));
        if (!(d2 <= edge_limit)) {
          ++rep.colour_edges_refused;
          std::snprintf(buf, sizeof buf,
                        "colour edge %llu->%llu (%s) refused: %.1f mm, %.2f deg from depth tracking, "
                        "chi2 %.1f > %.1f",
                        static_cast<unsigned long long>(a), static_cast<unsigned long long>(b), chain.c_str(),
                        r.tail<3>().norm() * 1e3, r.head<3>().norm() * 180 / M_PI, d2, edge_limit);
          rep.refusals.emplace_back(buf);
          continue;
        }
        sum_d2 += d2;
        // Eq. (s): the factor s minimising sum |t_d - s t_c|^2 in the metric of the
        // summed translation covariances, and its variance 1 / sum t_c^T W t_c.
        const Eigen::Matrix3d W = (cov.covariance + colour_cov).bottomRightCorner<3, 3>().inverse();
        scale_num += Z_c.translation().dot(W * cov.T_a_b.translation());
        scale_den += Z_c.translation().dot(W * Z_c.translation());
      }
      Information6d info = colour;
      if (!options_.colour_full_translation)  // translation only where depth cannot see it (as feature edges)
        info.bottomRightCorner<3, 3>() = P * colour.bottomRightCorner<3, 3>() * P;
      edges.push_back({a, b, Z_c, info, "colour", true});
    }
    if (gate && !edges.empty() && scale_den > 0) {
      // The chain's scale against depth tracking: a wrong scale biases every edge a
      // little, below each edge's gate, but the chain's edges together show it.
      const double s = scale_num / scale_den, sigma = 1 / std::sqrt(scale_den);
      const double z2 = (s - 1) * (s - 1) / (sigma * sigma),
                   limit = chi_square_quantile(1, options_.colour_gate_p);
      if (!(z2 <= limit)) {
        ++rep.chains_refused;
        rep.colour_edges_refused += static_cast<int>(edges.size());
        std::snprintf(buf, sizeof buf,
                      "chain %s refused: depth tracking over its %zu colour edges puts its scale at %.3f +- "
                      "%.3f of the colour scale (chi2 %.1f > %.1f)",
                      chain.c_str(), edges.size(), s, sigma, z2, limit);
        rep.refusals.emplace_back(buf);
        continue;
      }
    }
    if (gate && !edges.empty()) {
      const int dof = 6 * static_cast<int>(edges.size());
      const double chain_limit = chi_square_quantile(dof, options_.colour_gate_p);
      if (!(sum_d2 <= chain_limit)) {
        ++rep.chains_refused;
        rep.colour_edges_refused += static_cast<int>(edges.size());
        std::snprintf(buf, sizeof buf,
                      "chain %s refused: its %zu colour edges disagree with depth tracking, chi2 %.1f > %.1f "
                      "(%d dof)",
                      chain.c_str(), edges.size(), sum_d2, chain_limit, dof);
        rep.refusals.emplace_back(buf);
        continue;
      }
    }
    for (const auto& e : edges) {
      graph.add_edge(e);
      if (upto != kAll || gt_.empty()) continue;  // the check is of the final graph, with ground truth
      gt_check("colour edges", e.from, e.to, e.T_from_to, &colour_rotation_cov);
      const Eigen::Matrix3d depth_rotation_cov = tracked(e.from, e.to).covariance.topLeftCorner<3, 3>();
      gt_check("depth tracking over their spans", e.from, e.to, tracked_chained(e.from, e.to).T_a_b,
               &depth_rotation_cov);
    }
    rep.colour_edges_used += static_cast<int>(edges.size());
    if (options_.registration_edges && !edges.empty())
      for (std::size_t i = 1; i < ks.size(); ++i)
        graph.add_edge({ks[0], ks[i],
                        world_pose_of_keyframe(ks[0], upto).inverse() * world_pose_of_keyframe(ks[i], upto),
                        colour, "registration", true});
  }
  // Loop and feature edges: a metric motion between two depth frames, checked against the
  // tracked motion between them (the colour gate's pessimistic bound) and refused beyond
  // the 6-dof quantile of 1 - p. Feature edges, like colour edges, against gate_bound();
  // loop edges against the bound closed on every direction: a closure is a place
  // recognition hypothesis, and its failure is the alias along repeated structure, i.e.
  // along the direction depth tracking is weak in (the corridor's doors: metres off
  // after a hundred frames, which only that bound refuses).
  const auto add_metric_edge = [&](std::uint64_t a, std::uint64_t b, const Loop& m, const char* kind,
                                   double p, int& used, int& refused_count, std::vector<std::string>* listed,
                                   const Eigen::Matrix3d* open) {
    const double s2 = options_.depth_sigma_m * options_.depth_sigma_m;
    const Information6d info = m.information / s2;
    const Tracked chain = open ? gate_bound(a, b, *open) : tracked_chained(a, b);
    const Eigen::Matrix<double, 6, 1> r = discrepancy(m.T_ref_cur, chain.T_a_b);
    MotionCovariance own;  // the edge's covariance, regularised like the chain's
    own.append(Eigen::Isometry3d::Identity(), info);
    const double d2 = r.dot((chain.covariance + own.covariance()).ldlt().solve(r));
    const double limit = p > 0 ? chi_square_quantile(6, p) : 0;
    const bool refused = p > 0 && !(d2 <= limit);
    std::snprintf(buf, sizeof buf, "%s %llu->%llu: %.1f mm, %.2f deg from depth tracking, chi2 %.3g%s", kind,
                  static_cast<unsigned long long>(a), static_cast<unsigned long long>(b),
                  r.tail<3>().norm() * 1e3, r.head<3>().norm() * 180 / M_PI, d2,
                  refused ? (" > " + std::to_string(limit) + ": refused").c_str() : "");
    if (listed) listed->emplace_back(buf);
    if (refused) {
      ++refused_count;
      rep.refusals.emplace_back(buf);
      return;
    }
    graph.add_edge({a, b, m.T_ref_cur, info, kind, true});
    gt_check(std::string(kind) + " edges", a, b, m.T_ref_cur);
    ++used;
  };
  // Loop edges (loop_closure): weighted like one tracked frame, under the robust loss (a
  // closure that contradicts the rest of the graph is down-weighted, and counted so).
  for (const auto& [ends, loop] : loops_) {
    const auto [a, b] = ends;
    if (!loops || b > upto || !graph.has_vertex(a) || !graph.has_vertex(b)) continue;
    add_metric_edge(a, b, loop, "loop", options_.loop_gate_p, rep.loop_edges, rep.loop_edges_refused,
                    &rep.loops, nullptr);
  }
  // Feature edges (feature_motion): a frame against its colour keyframe, in every solve.
  for (const auto& f : features)
    add_metric_edge(f.a, f.b, f.weak, "feature", options_.feature_gate_p, rep.feature_edges,
                    rep.feature_edges_refused, nullptr, &f.P);
  rep.vertices = static_cast<int>(vertices.size());
  PoseGraphOptions solve_options = options_.graph;
  solve_options.weight_rounds = final_graph ? options_.colour_weight_rounds : 0;
  solve_options.weight_kinds = {"colour"};
  rep.result = graph.solve(solve_options);
  // Every frame: the tracked motion from the vertex before it, bracketed towards the next.
  for (auto it = depth_.lower_bound(from); it != end; ++it) {
    const auto& [seq, sd] = *it;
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
  auto& h = history_[chain];
  h[seq] = sfm_to_world;
  registrations_[chain] = h.rbegin()->second;
  add_answer(seq);
}

void AbsoluteTrajectory::add_answer(std::uint64_t seq) {
  if (!emitted_upto_ || seq > *emitted_upto_) answers_.insert(seq);
}

const SfmToWorld* AbsoluteTrajectory::registration_upto(const std::string& chain, std::uint64_t upto) const {
  const auto h = history_.find(chain);
  if (h == history_.end()) return nullptr;
  const auto it = h->second.upper_bound(upto);
  return it == h->second.begin() ? nullptr : &std::prev(it)->second;
}

bool AbsoluteTrajectory::registered_upto(std::uint64_t upto) const {
  for (const auto& [chain, h] : history_)
    if (registration_upto(chain, upto) != nullptr) return true;
  return false;
}

bool AbsoluteTrajectory::usable(std::uint64_t k, std::uint64_t upto) const {
  const auto it = keyframes_.find(k);
  return k <= upto && it != keyframes_.end() && depth_.count(k) != 0 &&
         registration_upto(it->second.chain, upto) != nullptr;
}

Eigen::Isometry3d AbsoluteTrajectory::world_pose_of_keyframe(std::uint64_t k, std::uint64_t upto) const {
  const Keyframe& kf = keyframes_.at(k);
  return registration_upto(kf.chain, upto)->pose(kf.T_sfm_camera) * T_sfmcam_camera_;
}

TrajectorySample AbsoluteTrajectory::compose(std::uint64_t seq, std::uint64_t upto) const {
  const auto& [stamp, T_icp_i] = depth_.at(seq);
  TrajectorySample s{seq, stamp, T_icp_i, "icp"};
  if (options_.mode == TrajectoryOptions::Mode::kIcp || registrations_.empty() || keyframes_.empty())
    return s;
  // Anchor: the latest registered keyframe at or before this frame, else the first after it.
  std::optional<std::uint64_t> anchor, next;
  const auto after = keyframes_.upper_bound(seq);
  for (auto b = std::make_reverse_iterator(after); b != keyframes_.rend(); ++b) {
    if (usable(b->first, upto)) {
      anchor = b->first;
      break;
    }
  }
  for (auto it = after; it != keyframes_.end() && it->first <= upto; ++it) {
    if (usable(it->first, upto)) {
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
  const Eigen::Isometry3d T_world_k = world_pose_of_keyframe(*anchor, upto);
  const auto& [stamp_k, T_icp_k] = depth_.at(*anchor);
  const Eigen::Isometry3d T_k_i = T_icp_k.inverse() * T_icp_i;
  s.T_world_camera = T_world_k * T_k_i;
  s.source = "sfm:" + std::to_string(*anchor);
  if (options_.between != TrajectoryOptions::Between::kBracket || !next || seq == *anchor) return s;
  // Bracketed: the discrepancy between the ICP and the SFM motion k -> k' spread in time.
  const auto& [stamp_n, T_icp_n] = depth_.at(*next);
  s.T_world_camera = bracket(T_world_k, world_pose_of_keyframe(*next, upto), T_icp_k, T_icp_n, T_icp_i,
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

std::vector<TrajectorySample> AbsoluteTrajectory::streaming(std::uint64_t from, std::uint64_t upto) {
  if (options_.mode == TrajectoryOptions::Mode::kIcp) {
    std::vector<TrajectorySample> out;
    for (auto it = depth_.lower_bound(from); it != depth_.end() && it->first <= upto; ++it)
      out.push_back(compose(it->first, upto));
    return out;
  }
  // A registration up to `upto`, not any received: one for a later seq may have come
  // early, and the poses must not depend on that.
  if (options_.streaming == TrajectoryOptions::Streaming::kPoseGraph && registered_upto(upto)) {
    FinalReport rep;
    ++streaming_solves_;
    return solve_graph(from, upto, rep);
  }
  std::vector<TrajectorySample> out;
  for (auto it = depth_.lower_bound(from); it != depth_.end() && it->first <= upto; ++it)
    out.push_back(compose(it->first, upto));
  return out;
}

std::vector<TrajectorySample> AbsoluteTrajectory::take_ready(bool flush) {
  std::vector<TrajectorySample> out;
  if (depth_.empty()) return out;
  const auto emit = [&](std::uint64_t upto, std::uint64_t asof) {
    const std::uint64_t from = emitted_upto_ ? *emitted_upto_ + 1 : 0;
    if (emitted_upto_ && upto <= *emitted_upto_) return;
    auto s = streaming(from, asof);
    for (auto& x : s)
      if (x.seq <= upto) out.push_back(std::move(x));
    if (!out.empty()) emitted_upto_ = std::max(emitted_upto_.value_or(0), out.back().seq);
  };
  if (options_.mode == TrajectoryOptions::Mode::kIcp) {
    emit(depth_.rbegin()->first, depth_.rbegin()->first);
    return out;
  }
  // Answers in seq order, each once the depth poses (and information, loop answers) up to it are in:
  // the frames up to it composed with the data up to it.
  const bool answered = options_.release != TrajectoryOptions::Release::kCovered;
  while (!answers_.empty()) {
    const std::uint64_t r = *answers_.begin();
    if (depth_.count(r) == 0 || (wait_info_ && (!info_upto_ || *info_upto_ < r)) ||
        (wait_loops_ && options_.streaming_loops && (!loops_upto_ || *loops_upto_ < r)) ||
        (wait_features_ && (!features_upto_ || *features_upto_ < r)))
      break;
    if (answered) {
      // The frames before it leave forward from the last answer; it with its own solve.
      if (answered_upto_ < static_cast<std::int64_t>(r)) break;
      if (r > 0) emit_forward(r - 1, out);
    }
    answers_.erase(answers_.begin());
    last_answer_ = r;
    const std::size_t before = out.size();
    emit(r, r);
    if (answered && out.size() > before && out.back().seq == r) anchor_.emplace(r, out.back().T_world_camera);
  }
  if (answered && answered_upto_ >= 0) {
    // Answered frames whose other data is in too (the ICP information and the feature
    // motions decide whether a frame gets a solve), up to the next answer still waiting.
    std::int64_t upto = answered_upto_;
    const auto limit = [&upto](bool wait, const std::optional<std::uint64_t>& got) {
      if (wait) upto = std::min(upto, got ? static_cast<std::int64_t>(*got) : -1);
    };
    limit(wait_info_, info_upto_);
    limit(wait_features_, features_upto_);
    limit(wait_loops_ && options_.streaming_loops, loops_upto_);
    if (!answers_.empty()) upto = std::min(upto, static_cast<std::int64_t>(*answers_.begin()) - 1);
    if (upto >= 0) emit_forward(static_cast<std::uint64_t>(upto), out);
  }
  if (flush) {
    emit(depth_.rbegin()->first, kAll);
    return out;
  }
  // The lag bound: frames the colour chain has not answered within max_lag_frames leave
  // with the data up to the last answer (counted: their pose depends on timing).
  const std::uint64_t newest = depth_.rbegin()->first;
  const auto lag = static_cast<std::uint64_t>(std::max(0, options_.max_lag_frames));
  if (newest >= lag) {
    const std::uint64_t upto = newest - lag;
    if (!emitted_upto_ || upto > *emitted_upto_) {
      const std::size_t before = out.size();
      emit(upto, last_answer_ ? std::max(*last_answer_, upto) : upto);
      lag_releases_ += static_cast<int>(out.size() - before);
    }
  }
  return out;
}

void AbsoluteTrajectory::emit_forward(std::uint64_t upto, std::vector<TrajectorySample>& out) {
  const std::uint64_t from = emitted_upto_ ? *emitted_upto_ + 1 : 0;
  const bool adaptive = options_.release == TrajectoryOptions::Release::kAdaptive;
  for (auto it = depth_.lower_bound(from); it != depth_.end() && it->first <= upto; ++it) {
    const std::uint64_t k = it->first;
    // kAdaptive: from the first frame that depth tracking since the anchor leaves a
    // translation direction unobserved, the frames wait for the answer covering them.
    if (adaptive) {
      const std::uint64_t a = anchor_ ? anchor_->first : depth_.begin()->first;
      if (k > a && !degenerate_translation(a, k).isZero()) return;
    }
    // A feature edge the graph takes (on a direction depth leaves degenerate) that came
    // since the anchor: the frame gets a solve over the data up to it.
    bool edge = false;
    if (registered_upto(k))
      for (auto f = features_.begin(); f != features_.end() && !edge; ++f)
        edge = f->first.second <= k && (!anchor_ || f->first.second > anchor_->first) &&
               depth_.count(f->first.first) &&
               !degenerate_translation(f->first.first, f->first.second).isZero();
    if (edge) {
      auto s = streaming(k, k);
      if (!s.empty() && s.back().seq == k) {
        anchor_.emplace(k, s.back().T_world_camera);
        out.push_back(std::move(s.back()));
        emitted_upto_ = k;
        continue;
      }
    }
    const auto& [stamp, D] = it->second;
    TrajectorySample s{k, stamp, D, "icp"};
    if (anchor_) {
      s.T_world_camera = anchor_->second * depth_.at(anchor_->first).second.inverse() * D;
      s.source = "graph:" + std::to_string(anchor_->first) + "+icp";
    }
    out.push_back(std::move(s));
    emitted_upto_ = k;
  }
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
