// Plane fitting from moments.
#include "rgbdflow/planes/plane_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace rgbdflow::planes {

void Moments::merge(const Moments& o) {
  if (o.n == 0) return;
  if (n == 0) {
    *this = o;
    return;
  }
  // Shift o's sums from o.ref to ref: q = p - o.ref = (p - ref) + (ref - o.ref) ... so
  // p - ref = q + delta with delta = o.ref - ref.
  const Eigen::Vector3d dl = o.ref - ref;
  const double on = o.n;
  const Eigen::Vector3d os = o.s;
  n += on;
  s += os + on * dl;
  sxx += o.sxx + 2 * dl.x() * os.x() + on * dl.x() * dl.x();
  syy += o.syy + 2 * dl.y() * os.y() + on * dl.y() * dl.y();
  szz += o.szz + 2 * dl.z() * os.z() + on * dl.z() * dl.z();
  sxy += o.sxy + dl.x() * os.y() + dl.y() * os.x() + on * dl.x() * dl.y();
  sxz += o.sxz + dl.x() * os.z() + dl.z() * os.x() + on * dl.x() * dl.z();
  syz += o.syz + dl.y() * os.z() + dl.z() * os.y() + on * dl.y() * dl.z();
}

double fit_mse(const Moments& m) {
  if (m.n < 3) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d mu = m.s / m.n;
  const double a = m.sxx / m.n - mu.x() * mu.x(), b = m.syy / m.n - mu.y() * mu.y();
  const double c = m.szz / m.n - mu.z() * mu.z();
  const double d = m.sxy / m.n - mu.x() * mu.y(), e = m.syz / m.n - mu.y() * mu.z();
  const double f = m.sxz / m.n - mu.x() * mu.z();
  // Smallest eigenvalue of C = [[a d f] [d b e] [f e c]]: the smallest root of
  // g(l) = l^3 - tr l^2 + c2 l - det C. g(0) = -det <= 0 and g is increasing and concave
  // on [0, l_min] (l_min <= tr / 3), so Newton from 0 converges monotonically from the
  // left; for a planar set l_min << the other roots and 3-4 steps suffice.
  const double tr = a + b + c;
  const double c2 = a * b + b * c + a * c - d * d - e * e - f * f;
  const double det = a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f);
  double l = 0;
  for (int it = 0; it < 12; ++it) {
    const double g = ((l - tr) * l + c2) * l - det;
    const double gd = (3 * l - 2 * tr) * l + c2;
    if (gd <= 0) break;
    const double step = -g / gd;
    l += step;
    if (std::abs(step) <= 1e-9 * l + 1e-18) break;
  }
  return std::max(0.0, l);
}

PlaneFitResult fit_plane(const Moments& m) {
  PlaneFitResult r;
  if (m.n < 3) return r;
  const Eigen::Vector3d mu = m.s / m.n;  // relative to ref
  Eigen::Matrix3d c;
  c(0, 0) = m.sxx / m.n - mu.x() * mu.x();
  c(1, 1) = m.syy / m.n - mu.y() * mu.y();
  c(2, 2) = m.szz / m.n - mu.z() * mu.z();
  c(0, 1) = c(1, 0) = m.sxy / m.n - mu.x() * mu.y();
  c(0, 2) = c(2, 0) = m.sxz / m.n - mu.x() * mu.z();
  c(1, 2) = c(2, 1) = m.syz / m.n - mu.y() * mu.z();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  r.ok = true;
  r.centroid = m.ref + mu;
  r.normal = es.eigenvectors().col(0).normalized();
  r.d = -r.normal.dot(r.centroid);
  if (r.d < 0) {  // face the camera at the origin
    r.normal = -r.normal;
    r.d = -r.d;
  }
  r.mse_m2 = std::max(0.0, ev(0));
  r.second_m2 = std::max(0.0, ev(1));
  const double sum = ev.sum();
  r.curvature = sum > 0 ? r.mse_m2 / sum : 0.0;
  return r;
}

PlaneFitResult fit_plane(const std::vector<Eigen::Vector3d>& points) {
  Moments m;
  if (!points.empty()) m.ref = points.front();
  for (const auto& p : points) m.add(p.x(), p.y(), p.z());
  return fit_plane(m);
}

double plane_rms(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& normal, double d) {
  if (points.empty()) return 0.0;
  double s = 0;
  for (const auto& p : points) {
    const double e = normal.dot(p) + d;
    s += e * e;
  }
  return std::sqrt(s / static_cast<double>(points.size()));
}

}  // namespace rgbdflow::planes
