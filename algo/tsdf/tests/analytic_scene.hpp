// Noise-free analytic depth rendering of planes and axis-aligned boxes, with the
// exact distance to their surfaces: ground truth for the vdb_fusion tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/tsdf/tsdf_volume.hpp"
#include "rgbdflow/types/pose.hpp"

namespace rgbdflow::vdb::test {

struct Plane {
  Eigen::Vector3d n;  ///< unit normal
  double d;           ///< n . x = d
};
struct Box {
  Eigen::Vector3d lo, hi;
};

struct Scene {
  std::vector<Plane> planes;
  std::vector<Box> boxes;

  /// Nearest positive ray parameter (ray o + t dir), or +inf.
  [[nodiscard]] double intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& dir) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Plane& p : planes) {
      const double den = p.n.dot(dir);
      if (std::abs(den) < 1e-12) continue;
      const double t = (p.d - p.n.dot(o)) / den;
      if (t > 1e-9) best = std::min(best, t);
    }
    for (const Box& b : boxes) {
      double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / dir[a];
        double ta = (b.lo[a] - o[a]) * inv, tb = (b.hi[a] - o[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 <= t1) {
        const double t = t0 > 1e-9 ? t0 : t1;
        if (t > 1e-9) best = std::min(best, t);
      }
    }
    return best;
  }

  /// Unsigned distance to the nearest surface [m].
  [[nodiscard]] double distance(const Eigen::Vector3d& x) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Plane& p : planes) best = std::min(best, std::abs(p.n.dot(x) - p.d));
    for (const Box& b : boxes) {
      const Eigen::Vector3d c = 0.5 * (b.lo + b.hi), h = 0.5 * (b.hi - b.lo);
      const Eigen::Vector3d q = (x - c).cwiseAbs() - h;
      const double outside = q.cwiseMax(0.0).norm();
      const double inside = std::min(q.maxCoeff(), 0.0);
      best = std::min(best, std::abs(outside + inside));
    }
    return best;
  }

  /// Depth image (z along the optical axis) seen from T_world_camera.
  [[nodiscard]] cv::Mat render(const PinholeCamera& K, const Eigen::Isometry3d& T_world_camera) const {
    cv::Mat depth(K.height, K.width, CV_32FC1, cv::Scalar(0));
    const Eigen::Vector3d o = T_world_camera.translation();
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3d ray_c((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        const double t = intersect(o, T_world_camera.linear() * ray_c);
        if (std::isfinite(t)) depth.at<float>(v, u) = static_cast<float>(t);  // ray_c.z = 1
      }
    return depth;
  }
};

/// Kinect-like 640x480 camera (f = 525 px), or the same field of view at w x h.
inline PinholeCamera test_camera(int w = 640, int h = 480) {
  const double f = 525.0 * w / 640.0;
  return {w, h, f, f, 0.5 * (w - 1), 0.5 * (h - 1)};
}

using rgbdflow::look_at;  // the test scenes' cameras (rgbdflow/types/pose.hpp)

}  // namespace rgbdflow::vdb::test
