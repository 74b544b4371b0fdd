// Plane-to-plane odometry (see plane_motion.hpp).
#include "plane_motion.hpp"

#include <cmath>

#include <Eigen/SVD>

namespace rgbdflow::planes {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

std::vector<std::pair<int, int>> match_planes(const std::vector<PlaneObservation>& ref,
                                              const std::vector<PlaneObservation>& cur,
                                              const Eigen::Isometry3d& T, const MotionOptions& o) {
  const double cos_max = std::cos(o.match_angle_deg * kDeg);
  const int nr = static_cast<int>(ref.size()), nc = static_cast<int>(cur.size());
  std::vector<double> cost(static_cast<std::size_t>(nr) * nc, -1.0);
  for (int j = 0; j < nc; ++j) {
    const Eigen::Vector3d n = T.linear() * cur[j].normal;
    const double d = cur[j].d - n.dot(T.translation());
    for (int i = 0; i < nr; ++i) {
      const double c = n.dot(ref[i].normal);
      const double off = std::abs(d - ref[i].d);
      if (c < cos_max || off > o.match_offset_m) continue;
      const double ang = std::acos(std::min(1.0, c)) / (o.match_angle_deg * kDeg);
      cost[static_cast<std::size_t>(i) * nc + j] = ang + off / o.match_offset_m;
    }
  }
  std::vector<std::pair<int, int>> m;
  for (int j = 0; j < nc; ++j) {
    int bi = -1;
    for (int i = 0; i < nr; ++i) {
      const double c = cost[static_cast<std::size_t>(i) * nc + j];
      if (c >= 0 && (bi < 0 || c < cost[static_cast<std::size_t>(bi) * nc + j])) bi = i;
    }
    if (bi < 0) continue;
    int bj = -1;  // mutual check
    for (int jj = 0; jj < nc; ++jj) {
      const double c = cost[static_cast<std::size_t>(bi) * nc + jj];
      if (c >= 0 && (bj < 0 || c < cost[static_cast<std::size_t>(bi) * nc + bj])) bj = jj;
    }
    if (bj == j) m.emplace_back(bi, j);
  }
  return m;
}

MotionResult motion_from_planes(const std::vector<PlaneObservation>& ref,
                                const std::vector<PlaneObservation>& cur,
                                const std::vector<std::pair<int, int>>& matches, const MotionOptions& o,
                                const Eigen::Isometry3d* prior) {
  MotionResult r;
  r.matches = matches;
  const bool can_use_prior = prior && o.prior_weight > 0;
  if (matches.size() < (can_use_prior ? 2u : 3u)) {
    r.status = "fewer than 3 matched planes (" + std::to_string(matches.size()) + ")";
    return r;
  }
  // Rotation (Kabsch on the normals).
  Eigen::Matrix3d Hm = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd N(matches.size(), 3);
  double wsum = 0;
  for (std::size_t k = 0; k < matches.size(); ++k) {
    const auto& a = ref[matches[k].first];
    const auto& b = cur[matches[k].second];
    const double w = std::sqrt(a.weight * b.weight);
    Hm += w * b.normal * a.normal.transpose();
    N.row(static_cast<Eigen::Index>(k)) = a.normal.transpose();
    wsum += w;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> nsvd(N);
  const Eigen::VectorXd sv = nsvd.singularValues();
  const double sq = std::sqrt(static_cast<double>(matches.size()));
  r.conditioning = sv.size() >= 3 ? sv(2) / sq : 0.0;
  if (r.conditioning < o.min_conditioning && can_use_prior && sv.size() >= 2 &&
      sv(1) / sq >= o.min_conditioning) {
    r.used_prior = true;  // rotation from two directions; the third translation axis from the prior
  } else if (r.conditioning < o.min_conditioning) {
    r.status = "matched plane normals do not span 3-D (conditioning " + std::to_string(r.conditioning) + ")";
    return r;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Hm, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  // Translation: weighted least squares of n_ref . t = d_cur - d_ref.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& [i, j] : matches) {
    const double w = std::sqrt(ref[i].weight * cur[j].weight);
    const Eigen::Vector3d n = ref[i].normal;
    A += w * n * n.transpose();
    rhs += w * n * (cur[j].d - ref[i].d);
  }
  if (r.used_prior) {
    A += o.prior_weight * wsum * Eigen::Matrix3d::Identity();
    rhs += o.prior_weight * wsum * prior->translation();
  }
  const Eigen::Vector3d t = A.ldlt().solve(rhs);
  double er = 0, et = 0;
  for (const auto& [i, j] : matches) {
    const double w = std::sqrt(ref[i].weight * cur[j].weight);
    const double c = std::min(1.0, (R * cur[j].normal).dot(ref[i].normal));
    const double ang = std::acos(std::max(-1.0, c));
    er += w * ang * ang;
    const double e = ref[i].normal.dot(t) - (cur[j].d - ref[i].d);
    et += w * e * e;
  }
  r.rotation_residual_deg = std::sqrt(er / wsum) / kDeg;
  r.translation_residual_m = std::sqrt(et / wsum);
  r.T_ref_cur.linear() = R;
  r.T_ref_cur.translation() = t;
  if (r.rotation_residual_deg > o.max_rotation_residual_deg) {
    r.status = "rotation residual " + std::to_string(r.rotation_residual_deg) + " deg above threshold";
    return r;
  }
  if (r.translation_residual_m > o.max_translation_residual_m) {
    r.status = "translation residual " + std::to_string(r.translation_residual_m) + " m above threshold";
    return r;
  }
  r.valid = true;
  return r;
}

MotionResult estimate_plane_motion(const std::vector<PlaneObservation>& ref,
                                   const std::vector<PlaneObservation>& cur, const Eigen::Isometry3d& prior,
                                   const MotionOptions& o) {
  return motion_from_planes(ref, cur, match_planes(ref, cur, prior, o), o, &prior);
}

PlaneOdometry::Step PlaneOdometry::track(const std::vector<PlaneObservation>& planes, bool skip) {
  Step st;
  if (!have_ref_) {
    if (skip) {
      st.status = "skipped before the first frame";
      return st;
    }
    ref_ = planes;
    have_ref_ = true;
    st.valid = true;
    st.T_world_camera = T_world_ref_;
    return st;
  }
  ++frames_since_ref_;
  // Prior: the last tracked pose in the reference, advanced at constant velocity.
  Eigen::Isometry3d prior = constant_velocity_ ? T_ref_last_ * velocity_ : T_ref_last_;
  if (skip) {
    st.status = "skipped";
    st.T_world_camera = T_world_ref_ * prior;
    T_ref_last_ = prior;
    return st;
  }
  st.motion = estimate_plane_motion(ref_, planes, prior, o_);
  if (!st.motion.valid) {
    st.status = st.motion.status;
    st.T_world_camera = T_world_ref_ * prior;
    T_ref_last_ = prior;
    if (++lost_ >= max_lost_) {  // re-initialise on this frame at its predicted pose
      T_world_ref_ = st.T_world_camera;
      ref_ = planes;
      frames_since_ref_ = 0;
      T_ref_last_ = Eigen::Isometry3d::Identity();
      lost_ = 0;
      st.status += "; re-initialised";
    }
    return st;
  }
  lost_ = 0;
  velocity_ = T_ref_last_.inverse() * st.motion.T_ref_cur;
  T_ref_last_ = st.motion.T_ref_cur;
  st.valid = true;
  st.T_world_camera = T_world_ref_ * st.motion.T_ref_cur;
  if (frames_since_ref_ >= keyframe_every_ || st.motion.matches.size() < 4) {
    T_world_ref_ = st.T_world_camera;
    ref_ = planes;
    frames_since_ref_ = 0;
    T_ref_last_ = Eigen::Isometry3d::Identity();
  }
  return st;
}

}  // namespace rgbdflow::planes
