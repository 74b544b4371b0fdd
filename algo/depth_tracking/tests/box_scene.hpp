// A tiny ray-cast depth renderer for the depth tracking tests and bench/icp: the inside of a room
// (axis-aligned box) with a few boxes standing in it. Exact depth, optional noise; no files.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"

namespace rgbdflow::mapping::test {

struct Box {
  Eigen::Vector3d lo, hi;
};

struct BoxScene {
  Box room{{-3.0, -1.5, -3.0}, {3.0, 1.2, 4.0}};  // y down: floor at +1.2 m
  std::vector<Box> boxes = {{{-1.2, 0.3, 1.5}, {-0.4, 1.2, 2.3}},
                            {{0.5, -0.2, 2.0}, {1.3, 1.2, 2.6}},
                            {{-0.3, 0.7, 0.9}, {0.2, 1.2, 1.3}},
                            {{1.8, -1.5, 3.0}, {3.0, 1.2, 4.0}}};
};

inline PinholeCamera vga() { return {640, 480, 525.0, 525.0, 319.5, 239.5}; }

// Slab test; returns entry/exit distances along the ray.
inline bool ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b, double& t0,
                    double& t1) {
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / d[a];
    double ta = (b.lo[a] - o[a]) * inv, tb = (b.hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 >= t0;
}

/// Depth image [m] seen by a camera at T_world_camera (z forward, y down).
inline cv::Mat render_depth(const BoxScene& s, const Eigen::Isometry3d& T_world_camera,
                            const PinholeCamera& k, double noise_m = 0.0, unsigned seed = 1,
                            double max_depth_m = 10.0) {
  cv::Mat depth(k.height, k.width, CV_32F, cv::Scalar(0));
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d o = T_world_camera.translation();
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray_c((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z = 1 along the ray
      const Eigen::Vector3d d = R * ray_c;
      double best = std::numeric_limits<double>::infinity(), t0, t1;
      if (ray_box(o, d, s.room, t0, t1) && t1 > 0) best = t1;  // inside the room: the exit wall
      for (const auto& b : s.boxes)
        if (ray_box(o, d, b, t0, t1) && t0 > 0) best = std::min(best, t0);
      if (std::isfinite(best) && best <= max_depth_m) {
        const double z = best + (noise_m > 0 ? noise_m * best * best * g(rng) : 0.0);
        depth.at<float>(v, u) = static_cast<float>(z);
      }
    }
  }
  return depth;
}

inline Eigen::Isometry3d pose(double rx, double ry, double rz, double tx, double ty, double tz) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(tx, ty, tz);
  return t;
}

}  // namespace rgbdflow::mapping::test
