// Linear triangulation + Gauss-Newton refinement with cheirality, reprojection and angle
// checks; multi-view refinement of tracks; scale linking.
#include "rgbdflow/sfm/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

namespace rgbdflow::colour {

bool refine_point(const std::vector<Eigen::Isometry3d>& T_cam_X, const std::vector<Eigen::Vector2d>& px,
                  const Eigen::Matrix3d& K, int iterations, Eigen::Vector3d& X, double* max_reprojection_px) {
  if (T_cam_X.size() != px.size()) throw std::invalid_argument("refine_point: size mismatch");
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  Eigen::Vector3d x = X;
  const auto residuals = [&](const Eigen::Vector3d& P, double& cost, double& worst) {
    cost = 0;
    worst = 0;
    for (std::size_t j = 0; j < px.size(); ++j) {
      const Eigen::Vector3d Y = T_cam_X[j] * P;
      if (Y.z() <= 0) return false;
      const double e = std::hypot(fx * Y.x() / Y.z() + cx - px[j].x(), fy * Y.y() / Y.z() + cy - px[j].y());
      cost += e * e;
      worst = std::max(worst, e);
    }
    return true;
  };
  double cost = 0, worst = 0;
  if (!residuals(x, cost, worst)) return false;
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < px.size(); ++j) {
      const Eigen::Vector3d Y = T_cam_X[j] * x;
      const double iz = 1.0 / Y.z();
      const Eigen::Vector2d r(fx * Y.x() * iz + cx - px[j].x(), fy * Y.y() * iz + cy - px[j].y());
      Eigen::Matrix<double, 2, 3> dY;
      dY << fx * iz, 0, -fx * Y.x() * iz * iz, 0, fy * iz, -fy * Y.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> J = dY * T_cam_X[j].linear();
      H += J.transpose() * J;
      g += J.transpose() * r;
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const Eigen::Vector3d step = ldlt.solve(-g);
    if (!step.allFinite()) return false;
    const Eigen::Vector3d x_new = x + step;
    double c_new = 0, w_new = 0;
    if (!residuals(x_new, c_new, w_new) || c_new > cost) break;  // no descent: keep the last
    const bool converged = step.norm() < 1e-12 * std::max(1.0, x.norm());
    x = x_new;
    cost = c_new;
    worst = w_new;
    if (converged) break;
  }
  X = x;
  if (max_reprojection_px != nullptr) *max_reprojection_px = worst;
  return true;
}

double range_sigma_per_px(const std::vector<Eigen::Isometry3d>& T_cam_X, const Eigen::Matrix3d& K,
                          const Eigen::Vector3d& X, std::size_t ray_from) {
  if (ray_from >= T_cam_X.size()) throw std::invalid_argument("range_sigma_per_px: no such view");
  const double fx = K(0, 0), fy = K(1, 1);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (const auto& T : T_cam_X) {
    const Eigen::Vector3d Y = T * X;
    if (Y.z() <= 0) return std::numeric_limits<double>::infinity();
    const double iz = 1.0 / Y.z();
    Eigen::Matrix<double, 2, 3> dY;
    dY << fx * iz, 0, -fx * Y.x() * iz * iz, 0, fy * iz, -fy * Y.y() * iz * iz;
    const Eigen::Matrix<double, 2, 3> J = dY * T.linear();
    H += J.transpose() * J;
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d = (X - T_cam_X[ray_from].inverse().translation()).normalized();
  const double var = d.dot(ldlt.solve(d));
  return var > 0 && std::isfinite(var) ? std::sqrt(var) : std::numeric_limits<double>::infinity();
}

double max_ray_angle_deg(const std::vector<Eigen::Isometry3d>& T_cam_X, const Eigen::Vector3d& X) {
  double best = 0;
  for (std::size_t a = 0; a < T_cam_X.size(); ++a)
    for (std::size_t b = a + 1; b < T_cam_X.size(); ++b) {
      const Eigen::Vector3d ra = (X - T_cam_X[a].inverse().translation()).normalized();
      const Eigen::Vector3d rb = (X - T_cam_X[b].inverse().translation()).normalized();
      best = std::max(best, std::acos(std::clamp(ra.dot(rb), -1.0, 1.0)));
    }
  return best * 180.0 / M_PI;
}

TriangulationResult triangulate(const std::vector<cv::Point2d>& ref_px,
                                const std::vector<cv::Point2d>& cur_px, const Eigen::Matrix3d& K,
                                const Eigen::Isometry3d& T_cur_ref, const TriangulationOptions& o) {
  if (ref_px.size() != cur_px.size()) throw std::invalid_argument("triangulate: size mismatch");
  TriangulationResult r;
  Eigen::Matrix<double, 3, 4> P1 = Eigen::Matrix<double, 3, 4>::Zero(), P2;
  P1.leftCols<3>() = K;
  P2 = K * T_cur_ref.matrix().topRows<3>();
  const Eigen::Vector3d c2 = T_cur_ref.inverse().translation();  // cur centre in ref frame
  const double cos_min = std::cos(o.min_angle_deg * M_PI / 180.0);
  const std::vector<Eigen::Isometry3d> views = {Eigen::Isometry3d::Identity(), T_cur_ref};
  r.points.reserve(ref_px.size());
  for (std::size_t i = 0; i < ref_px.size(); ++i) {
    const double u1 = ref_px[i].x, v1 = ref_px[i].y, u2 = cur_px[i].x, v2 = cur_px[i].y;
    Eigen::Matrix4d A;
    A.row(0) = u1 * P1.row(2) - P1.row(0);
    A.row(1) = v1 * P1.row(2) - P1.row(1);
    A.row(2) = u2 * P2.row(2) - P2.row(0);
    A.row(3) = v2 * P2.row(2) - P2.row(1);
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d Xh = svd.matrixV().col(3);
    if (std::abs(Xh.w()) < 1e-12) {
      ++r.rejected_cheirality;  // at infinity
      continue;
    }
    Eigen::Vector3d X = Xh.head<3>() / Xh.w();
    if (o.refine_iterations > 0 && X.z() > 0 && (T_cur_ref * X).z() > 0) {
      const Eigen::Vector3d X_dlt = X;
      if (!refine_point(views, {Eigen::Vector2d(u1, v1), Eigen::Vector2d(u2, v2)}, K, o.refine_iterations, X))
        X = X_dlt;
    }
    const Eigen::Vector3d Y = T_cur_ref * X;
    if (X.z() <= 0 || Y.z() <= 0) {
      ++r.rejected_cheirality;
      continue;
    }
    const Eigen::Vector3d p1 = K * X, p2 = K * Y;
    const double e1 = std::hypot(p1.x() / p1.z() - u1, p1.y() / p1.z() - v1);
    const double e2 = std::hypot(p2.x() / p2.z() - u2, p2.y() / p2.z() - v2);
    const double err = std::max(e1, e2);
    if (err > o.max_reprojection_px) {
      ++r.rejected_reprojection;
      continue;
    }
    const double cosang = X.normalized().dot((X - c2).normalized());
    if (cosang > cos_min) {
      ++r.rejected_angle;
      continue;
    }
    r.points.push_back(
        {static_cast<int>(i), X, err, std::acos(std::clamp(cosang, -1.0, 1.0)) * 180.0 / M_PI});
  }
  return r;
}

ScaleLink link_scale(const std::unordered_map<int, double>& z_prev,
                     const std::unordered_map<int, double>& z_new, int min_common) {
  ScaleLink s;
  std::vector<double> logr;
  for (const auto& [kp, z] : z_new) {
    const auto it = z_prev.find(kp);
    if (it == z_prev.end() || z <= 0 || it->second <= 0) continue;
    logr.push_back(std::log(it->second / z));
  }
  s.common = static_cast<int>(logr.size());
  if (s.common < std::max(1, min_common)) return s;
  auto mid = logr.begin() + static_cast<std::ptrdiff_t>(logr.size() / 2);
  std::nth_element(logr.begin(), mid, logr.end());
  const double med = *mid;
  std::vector<double> dev;
  dev.reserve(logr.size());
  for (double l : logr) dev.push_back(std::abs(l - med));
  auto dmid = dev.begin() + static_cast<std::ptrdiff_t>(dev.size() / 2);
  std::nth_element(dev.begin(), dmid, dev.end());
  s.mad = *dmid;
  s.scale = std::exp(med);
  s.valid = true;
  return s;
}

}  // namespace rgbdflow::colour
