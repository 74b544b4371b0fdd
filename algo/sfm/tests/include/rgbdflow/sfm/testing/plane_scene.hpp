// A tiny ray-cast RGB-D renderer for the colour node tests: a textured wall at 4 m and
// a textured board at 2 m in front of its left half, seen by a depth camera and a
// colour camera (with extrinsics). Exact depth; pixel-accurate, deterministic.
#pragma once

#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::colour::testing {

class PlaneScene {
 public:
  explicit PlaneScene(unsigned seed = 3) {
    cv::Mat noise(1024, 1024, CV_8UC1);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(noise, texture_, cv::Size(0, 0), 1.5);
    cv::normalize(texture_, texture_, 0, 255, cv::NORM_MINMAX);
  }

  /// Renders the frame with the depth camera at T_world_depth. `textured` = false gives
  /// a uniform grey image (no texture) with the same depth.
  [[nodiscard]] RgbdFrame render(const Eigen::Isometry3d& T_world_depth, std::uint64_t index,
                                 const Eigen::Isometry3d& T_color_depth = Eigen::Isometry3d::Identity(),
                                 bool textured = true) const {
    RgbdFrame f;
    f.depth_camera = {640, 480, 525, 525, 319.5, 239.5};
    f.color_camera = f.depth_camera;
    f.T_color_depth = T_color_depth;
    f.index = index;
    f.stamp_s = index / 30.0;
    f.T_world_camera_gt = T_world_depth;
    f.source = "test:planes";
    f.depth = cv::Mat(480, 640, CV_32F);
    f.color = cv::Mat(480, 640, CV_8UC3);
    const Eigen::Isometry3d T_world_color = T_world_depth * T_color_depth.inverse();
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        double z = 0, g = 0;
        cast(T_world_depth, f.depth_camera, u, v, &z, nullptr);
        f.depth.at<float>(v, u) = static_cast<float>(z);
        cast(T_world_color, f.color_camera, u, v, nullptr, &g);
        const auto c = static_cast<std::uint8_t>(textured ? g : 128.0);
        f.color.at<cv::Vec3b>(v, u) = cv::Vec3b(c, c, c);
      }
    return f;
  }

 private:
  // Nearest hit of pixel (u, v) of camera `cam` at T_world_cam: z along the optical axis, grey value.
  void cast(const Eigen::Isometry3d& T_world_cam, const PinholeCamera& cam, int u, int v, double* z_out,
            double* grey_out) const {
    const Eigen::Vector3d d_cam((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
    const Eigen::Vector3d o = T_world_cam.translation();
    const Eigen::Vector3d d = T_world_cam.rotation() * d_cam;
    double best = 1e9, gx = 0, gy = 0;
    // Board: z = 2, x in [-1.6, -0.1], y in [-1.2, 1.2]; wall: z = 4.
    for (const auto& [plane_z, board] : {std::pair{2.0, true}, std::pair{4.0, false}}) {
      if (std::abs(d.z()) < 1e-9) continue;
      const double s = (plane_z - o.z()) / d.z();
      if (s <= 0 || s >= best) continue;
      const Eigen::Vector3d p = o + s * d;
      if (board && (p.x() < -1.6 || p.x() > -0.1 || p.y() < -1.2 || p.y() > 1.2)) continue;
      best = s;
      gx = p.x() + (board ? 7.3 : 0.0);
      gy = p.y() + (board ? 3.1 : 0.0);
    }
    if (z_out) *z_out = best < 1e9 ? best * d_cam.z() : 0.0;  // d_cam.z() = 1: s is the z of the camera ray
    if (grey_out) *grey_out = sample(gx / 0.015, gy / 0.015);
  }

  double sample(double x, double y) const {
    const double xf = std::floor(x), yf = std::floor(y);
    const int x0 = static_cast<int>(xf) & 1023, y0 = static_cast<int>(yf) & 1023;
    const int x1 = (x0 + 1) & 1023, y1 = (y0 + 1) & 1023;
    const double a = x - xf, b = y - yf;
    const auto t = [&](int yy, int xx) { return static_cast<double>(texture_.at<std::uint8_t>(yy, xx)); };
    return (1 - b) * ((1 - a) * t(y0, x0) + a * t(y0, x1)) + b * ((1 - a) * t(y1, x0) + a * t(y1, x1));
  }

  cv::Mat texture_;
};

}  // namespace rgbdflow::colour::testing
