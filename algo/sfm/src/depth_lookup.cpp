// Depth image -> colour camera z-buffer, and consistent depth at a keypoint.
#include "rgbdflow/sfm/depth_lookup.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rgbdflow::colour {

namespace {
bool identity(const Eigen::Isometry3d& T) { return T.matrix().isApprox(Eigen::Matrix4d::Identity(), 1e-12); }
bool same_camera(const PinholeCamera& a, const PinholeCamera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy;
}
}  // namespace

ColourDepth::ColourDepth(const cv::Mat& depth, const PinholeCamera& dc, const PinholeCamera& cc,
                         const Eigen::Isometry3d& T_color_depth, const DepthLookupOptions& options)
    : colour_(cc), T_depth_color_(T_color_depth.inverse()), options_(options) {
  if (!depth.empty() && depth.type() != CV_32FC1)
    throw std::invalid_argument("ColourDepth: depth must be CV_32FC1");
  if (depth.empty()) {
    z_ = cv::Mat::zeros(cc.height, cc.width, CV_32F);
    return;
  }
  const auto valid = [&](float z) { return z >= options_.min_depth_m && z <= options_.max_depth_m; };
  if (identity(T_color_depth) && same_camera(dc, cc)) {
    z_.create(depth.size(), CV_32F);
    for (int v = 0; v < depth.rows; ++v) {
      const float* s = depth.ptr<float>(v);
      float* d = z_.ptr<float>(v);
      for (int u = 0; u < depth.cols; ++u) d[u] = valid(s[u]) ? s[u] : 0.f;
    }
    return;
  }
  // Forward-project every depth pixel into the colour image; keep the nearest surface.
  z_ = cv::Mat::zeros(cc.height, cc.width, CV_32F);
  const Eigen::Matrix3d R = T_color_depth.rotation();
  const Eigen::Vector3d t = T_color_depth.translation();
  for (int v = 0; v < depth.rows; ++v) {
    const float* s = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const float z = s[u];
      if (!valid(z)) continue;
      const Eigen::Vector3d X((u - dc.cx) * z / dc.fx, (v - dc.cy) * z / dc.fy, z);  // eq. (1)
      const Eigen::Vector3d Y = R * X + t;
      if (Y.z() <= 0) continue;
      const int uc = static_cast<int>(std::lround(cc.fx * Y.x() / Y.z() + cc.cx));
      const int vc = static_cast<int>(std::lround(cc.fy * Y.y() / Y.z() + cc.cy));
      if (uc < 0 || vc < 0 || uc >= cc.width || vc >= cc.height) continue;
      float& d = z_.at<float>(vc, uc);
      const auto zc = static_cast<float>(Y.z());
      if (d == 0.f || zc < d) d = zc;
    }
  }
}

std::optional<Eigen::Vector3d> ColourDepth::point_colour(double u, double v) const {
  const int ui = static_cast<int>(std::lround(u));
  const int vi = static_cast<int>(std::lround(v));
  if (ui < 1 || vi < 1 || ui >= z_.cols - 1 || vi >= z_.rows - 1) return std::nullopt;
  // The 3x3 neighbourhood must be one surface: no depth edge under the keypoint.
  float zs[9];
  int n = 0;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      const float z = z_.at<float>(vi + dv, ui + du);
      if (z > 0.f) zs[n++] = z;
    }
  if (n < 5) return std::nullopt;  // mostly holes: unreliable
  const auto mm = std::minmax_element(zs, zs + n);
  const float spread = *mm.second - *mm.first;  // read before nth_element reorders zs
  std::nth_element(zs, zs + n / 2, zs + n);
  const double z = zs[n / 2];
  if (spread > options_.max_rel_step * z) return std::nullopt;
  return Eigen::Vector3d((u - colour_.cx) * z / colour_.fx, (v - colour_.cy) * z / colour_.fy, z);  // eq. (1)
}

std::optional<Eigen::Vector3d> ColourDepth::point_depth(double u, double v) const {
  auto X = point_colour(u, v);
  if (X) *X = T_depth_color_ * *X;
  return X;
}

std::optional<ColourDepth> colour_depth(const RgbdFrame* frame, const DepthLookupOptions& o) {
  if (frame == nullptr || frame->depth.empty()) return std::nullopt;
  return ColourDepth(frame->depth, frame->depth_camera, frame->color_camera, frame->T_color_depth, o);
}

}  // namespace rgbdflow::colour
