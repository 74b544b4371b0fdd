// Depth at a colour pixel: the depth image projected into the colour camera through
// the depth-to-colour extrinsics (z-buffered), then eq. (1) back-projection at the
// keypoint. Shared by five_point (depth-aided outlier rejection) and triangulation.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::colour {

struct DepthLookupOptions {
  double min_depth_m = 0.1;    ///< closer is treated as missing
  double max_depth_m = 10.0;   ///< farther is missing (also catches 65535 mm values)
  double max_rel_step = 0.05;  ///< reject if the 3x3 neighbourhood spans more than this share of z
};

/// The depth of one frame as seen from its colour camera.
class ColourDepth {
 public:
  /// `depth`: CV_32FC1 [m], 0 = missing. T_color_depth maps depth-camera points into
  /// the colour camera. When the cameras coincide, no re-projection is done.
  ColourDepth(const cv::Mat& depth, const PinholeCamera& depth_camera, const PinholeCamera& colour_camera,
              const Eigen::Isometry3d& T_color_depth, const DepthLookupOptions& options = {});

  /// The point seen at colour pixel (u, v), in the colour camera frame, by eq. (1):
  /// X = ((u - cx) z / fx, (v - cy) z / fy, z). Empty when no consistent depth.
  [[nodiscard]] std::optional<Eigen::Vector3d> point_colour(double u, double v) const;
  /// The same point in the depth camera frame.
  [[nodiscard]] std::optional<Eigen::Vector3d> point_depth(double u, double v) const;

  [[nodiscard]] const cv::Mat& z_colour() const { return z_; }  ///< CV_32F, colour size, z in colour frame
  [[nodiscard]] const Eigen::Isometry3d& T_depth_color() const { return T_depth_color_; }

 private:
  cv::Mat z_;
  PinholeCamera colour_;
  Eigen::Isometry3d T_depth_color_;
  DepthLookupOptions options_;
};

/// The depth of `frame` seen from its colour camera; nullopt without a frame or depth.
[[nodiscard]] std::optional<ColourDepth> colour_depth(const RgbdFrame* frame,
                                                      const DepthLookupOptions& options);

}  // namespace rgbdflow::colour
