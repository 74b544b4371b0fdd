// Linear triangulation with cheirality, reprojection and angle checks; scale linking.
#include "triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/SVD>

namespace rgbdflow::colour {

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
    const Eigen::Vector3d X = Xh.head<3>() / Xh.w();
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
