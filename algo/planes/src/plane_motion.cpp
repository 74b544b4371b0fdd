// Plane-to-plane odometry (see plane_motion.hpp).
#include "rgbdflow/planes/plane_motion.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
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

namespace {

// A point of the plane: its centroid projected onto it (the foot point -d n when the
// observation carries no centroid).
Eigen::Vector3d point_on(const PlaneObservation& p) {
  return p.centroid - (p.normal.dot(p.centroid) + p.d) * p.normal;
}

struct Solved {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();  ///< normal equations of the translation
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double wsum = 0;
  Eigen::Vector3d sv = Eigen::Vector3d::Zero();  ///< singular values of the stacked normals / sqrt(n)
};

Eigen::Matrix3d kabsch(const Eigen::Matrix3d& H) {  // R maximising trace(R H), H = sum w cur ref^T
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * D * svd.matrixU().transpose();
}

// Rotation from the normals and the translation normal equations at the centroids.
Solved solve_planes(const std::vector<PlaneObservation>& ref, const std::vector<PlaneObservation>& cur,
                    const std::vector<std::pair<int, int>>& m) {
  Solved s;
  if (m.empty()) return s;  // no plane matched (Eigen's SVD of a 0x3 matrix crashes)
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd N(m.size(), 3);
  for (std::size_t k = 0; k < m.size(); ++k) {
    const auto& a = ref[m[k].first];
    const auto& b = cur[m[k].second];
    const double w = std::sqrt(a.weight * b.weight);
    H += w * b.normal * a.normal.transpose();
    N.row(static_cast<Eigen::Index>(k)) = a.normal.transpose();
    s.wsum += w;
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(N).singularValues();
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(3, sv.size()); ++i)
    s.sv(i) = sv(i) / std::sqrt(static_cast<double>(m.size()));
  s.R = kabsch(H);
  for (const auto& [i, j] : m) {
    const double w = 0.5 * std::sqrt(ref[i].weight * cur[j].weight);
    // c_cur mapped into ref lies on the ref plane: n_ref . t = -d_ref - n_ref . R c_cur.
    const Eigen::Vector3d nr = ref[i].normal;
    s.A += w * nr * nr.transpose();
    s.rhs += w * nr * (-ref[i].d - nr.dot(s.R * point_on(cur[j])));
    // c_ref lies on the cur plane mapped into ref: m . t = m . c_ref + d_cur, m = R n_cur.
    const Eigen::Vector3d nc = s.R * cur[j].normal;
    s.A += w * nc * nc.transpose();
    s.rhs += w * nc * (nc.dot(point_on(ref[i])) + cur[j].d);
  }
  return s;
}

// Angle [rad] and offset [m] residual of one match under (R, t).
std::pair<double, double> match_residual(const PlaneObservation& r, const PlaneObservation& c,
                                         const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  const double ang = std::acos(std::clamp((R * c.normal).dot(r.normal), -1.0, 1.0));
  const double e1 = r.normal.dot(R * point_on(c) + t) + r.d;
  const double e2 = (R * c.normal).dot(point_on(r) - t) + c.d;
  return {ang, std::sqrt(0.5 * (e1 * e1 + e2 * e2))};
}

// Points inlying (R, t) within thr.
std::vector<int> point_inliers(const std::vector<PointMatch>& p, const Eigen::Matrix3d& R,
                               const Eigen::Vector3d& t, double thr) {
  std::vector<int> in;
  for (std::size_t k = 0; k < p.size(); ++k)
    if ((p[k].ref - R * p[k].cur - t).norm() < thr) in.push_back(static_cast<int>(k));
  return in;
}

// R, t from points: 3-point RANSAC, then Umeyama (no scale) on the inliers, twice.
bool motion_from_points(const std::vector<PointMatch>& p, const MotionOptions& o, Eigen::Matrix3d& R,
                        Eigen::Vector3d& t, std::vector<int>& inliers) {
  if (p.size() < 3) return false;
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, p.size() - 1);
  auto fit = [&](const std::vector<int>& idx, Eigen::Matrix3d& Rf, Eigen::Vector3d& tf) {
    Eigen::Matrix3Xd A(3, idx.size()), B(3, idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
      A.col(static_cast<Eigen::Index>(k)) = p[idx[k]].cur,
      B.col(static_cast<Eigen::Index>(k)) = p[idx[k]].ref;
    const Eigen::Matrix4d T = Eigen::umeyama(A, B, false);
    Rf = T.topLeftCorner<3, 3>();
    tf = T.topRightCorner<3, 1>();
  };
  inliers.clear();
  for (int it = 0; it < o.point_ransac_iterations; ++it) {
    const std::vector<int> s = {static_cast<int>(pick(rng)), static_cast<int>(pick(rng)),
                                static_cast<int>(pick(rng))};
    const Eigen::Vector3d a = p[s[1]].cur - p[s[0]].cur, b = p[s[2]].cur - p[s[0]].cur;
    if (a.cross(b).norm() < 1e-4) continue;  // (near-)collinear sample: < 1 cm^2 triangle * 2
    Eigen::Matrix3d Rh;
    Eigen::Vector3d th;
    fit(s, Rh, th);
    std::vector<int> in = point_inliers(p, Rh, th, o.point_inlier_m);
    if (in.size() > inliers.size()) inliers = std::move(in), R = Rh, t = th;
  }
  for (int pass = 0; pass < 2 && inliers.size() >= 3; ++pass) {
    fit(inliers, R, t);
    inliers = point_inliers(p, R, t, o.point_inlier_m);
  }
  return inliers.size() >= 3;
}

}  // namespace

MotionResult motion_from_planes(const std::vector<PlaneObservation>& ref,
                                const std::vector<PlaneObservation>& cur,
                                const std::vector<std::pair<int, int>>& matches, const MotionOptions& o,
                                const Eigen::Isometry3d* prior, const std::vector<PointMatch>* points) {
  MotionResult r;
  r.matches = matches;
  const bool have_points = points && static_cast<int>(points->size()) >= std::max(3, o.min_point_inliers);
  const bool can_use_prior = prior && o.prior_weight > 0;
  if (matches.size() < 3 && !have_points && !(can_use_prior && matches.size() == 2)) {
    r.status = "fewer than 3 matched planes (" + std::to_string(matches.size()) + ")";
    return r;
  }
  Solved s;
  enum class Mode { kPlanes, kPrior, kPointAxis, kPoints } mode = Mode::kPlanes;
  for (;;) {
    s = solve_planes(ref, cur, r.matches);
    r.conditioning = r.matches.size() >= 3 ? s.sv(2) : 0.0;
    const bool two_dirs = r.matches.size() >= 2 && s.sv(1) >= o.min_conditioning;
    if (r.matches.size() >= 3 && r.conditioning >= o.min_conditioning) {
      mode = Mode::kPlanes;
    } else if (two_dirs && have_points) {
      mode = Mode::kPointAxis;
    } else if (have_points) {
      mode = Mode::kPoints;
    } else if (two_dirs && can_use_prior) {
      mode = Mode::kPrior;
    } else {
      r.status =
          r.matches.size() < 3
              ? "fewer than 3 matched planes (" + std::to_string(r.matches.size()) + ")"
              : "matched plane normals do not span 3-D (conditioning " + std::to_string(r.conditioning) + ")";
      return r;
    }
    if (mode == Mode::kPlanes) {
      s.t = s.A.ldlt().solve(s.rhs);
    } else if (mode == Mode::kPrior) {
      r.used_prior = true;  // rotation from two directions; the third translation axis from the prior
      s.t = (s.A + o.prior_weight * s.wsum * Eigen::Matrix3d::Identity())
                .ldlt()
                .solve(s.rhs + o.prior_weight * s.wsum * prior->translation());
    } else if (mode == Mode::kPointAxis) {
      // The planes fix t within the span of their normals; the points the axis u.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s.A);
      const Eigen::Vector3d u = es.eigenvectors().col(0);
      Eigen::Vector3d t_span = Eigen::Vector3d::Zero();
      for (int k = 1; k < 3; ++k) {
        const Eigen::Vector3d v = es.eigenvectors().col(k);
        t_span += v * (v.dot(s.rhs) / es.eigenvalues()(k));
      }
      std::vector<double> along;
      for (const auto& pm : *points) along.push_back(u.dot(pm.ref - s.R * pm.cur));
      std::vector<int> best;
      for (double a : along) {  // 1-D RANSAC: every point proposes the offset along u
        std::vector<int> in = point_inliers(*points, s.R, t_span + a * u, o.point_inlier_m);
        if (in.size() > best.size()) best = std::move(in);
      }
      for (int pass = 0; pass < 2 && !best.empty(); ++pass) {
        double m = 0;
        for (int k : best) m += along[k];
        s.t = t_span + (m / static_cast<double>(best.size())) * u;
        best = point_inliers(*points, s.R, s.t, o.point_inlier_m);
      }
      r.point_dof = 1;
      r.point_inliers = static_cast<int>(best.size());
    } else {
      std::vector<int> in;
      if (!motion_from_points(*points, o, s.R, s.t, in)) in.clear();
      r.point_dof = 6;
      r.point_inliers = static_cast<int>(in.size());
    }
    if (!o.prune_matches || mode == Mode::kPoints || r.matches.size() <= 2) break;
    // Drop the worst match above a threshold and solve again.
    int worst = -1;
    double worst_excess = 1.0;
    for (std::size_t k = 0; k < r.matches.size(); ++k) {
      const auto [ang, off] = match_residual(ref[r.matches[k].first], cur[r.matches[k].second], s.R, s.t);
      const double excess =
          std::max(ang / (o.max_rotation_residual_deg * kDeg), off / o.max_translation_residual_m);
      if (excess > worst_excess) worst_excess = excess, worst = static_cast<int>(k);
    }
    if (worst < 0) break;
    r.matches.erase(r.matches.begin() + worst);
  }
  double er = 0, et = 0, wsum = 0;
  for (const auto& [i, j] : r.matches) {
    if (mode == Mode::kPoints) break;  // planes play no part in this motion
    const double w = std::sqrt(ref[i].weight * cur[j].weight);
    const auto [ang, off] = match_residual(ref[i], cur[j], s.R, s.t);
    er += w * ang * ang, et += w * off * off, wsum += w;
  }
  if (wsum > 0) {
    r.rotation_residual_deg = std::sqrt(er / wsum) / kDeg;
    r.translation_residual_m = std::sqrt(et / wsum);
  }
  if (r.point_dof > 0) {  // the residual of the points that carry the motion
    const auto in = point_inliers(*points, s.R, s.t, o.point_inlier_m);
    double e2 = 0;
    for (int k : in) e2 += ((*points)[k].ref - s.R * (*points)[k].cur - s.t).squaredNorm();
    if (!in.empty()) r.translation_residual_m = std::max(r.translation_residual_m, std::sqrt(e2 / in.size()));
  }
  r.T_ref_cur.linear() = s.R;
  r.T_ref_cur.translation() = s.t;
  if (r.point_dof > 0 && (r.point_inliers < o.min_point_inliers ||
                          r.point_inliers < o.min_point_inlier_share * static_cast<double>(points->size()))) {
    r.status = "too few point inliers (" + std::to_string(r.point_inliers) + " of " +
               std::to_string(points->size()) + ")";
    return r;
  }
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
                                   const MotionOptions& o, const std::vector<PointMatch>* points) {
  return motion_from_planes(ref, cur, match_planes(ref, cur, prior, o), o, &prior, points);
}

PlaneOdometry::Step PlaneOdometry::track(const std::vector<PlaneObservation>& planes, bool skip,
                                         const std::vector<PointMatch>* points) {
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
  Eigen::Isometry3d prior = policy_.constant_velocity ? T_ref_last_ * velocity_ : T_ref_last_;
  if (skip) {
    st.status = "skipped";
    st.T_world_camera = T_world_ref_ * prior;
    T_ref_last_ = prior;
    return st;
  }
  st.motion = estimate_plane_motion(ref_, planes, prior, o_, points);
  if (!st.motion.valid) {
    st.status = st.motion.status;
    st.T_world_camera = T_world_ref_ * prior;
    T_ref_last_ = prior;
    if (++lost_ >= policy_.max_lost) {  // re-initialise on this frame at its predicted pose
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
  if (frames_since_ref_ >= policy_.keyframe_every || st.motion.matches.size() < 4) {
    T_world_ref_ = st.T_world_camera;
    ref_ = planes;
    frames_since_ref_ = 0;
    T_ref_last_ = Eigen::Isometry3d::Identity();
  }
  return st;
}

}  // namespace rgbdflow::planes
