// RGB-D payload types: camera models, frames with colour and depth, poses.
// Plain data on Eigen and OpenCV core types; no algorithm code here.
#pragma once

#include <array>
#include <cstdint>
#include <vector>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/graph/message.hpp"

namespace rgbdflow {

/// Pinhole camera (no distortion after rectification). Pixel centres at integer
/// coordinates: u = fx * x / z + cx.
struct PinholeCamera {
  int width = 0;   ///< [px]
  int height = 0;  ///< [px]
  double fx = 0;   ///< [px]
  double fy = 0;   ///< [px]
  double cx = 0;   ///< [px]
  double cy = 0;   ///< [px]

  [[nodiscard]] Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  /// Eq. (1) of the enhanced-mapping method: pixel + depth -> camera point.
  [[nodiscard]] Eigen::Vector3d back_project(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
  /// The same camera at another resolution (intrinsics scaled).
  [[nodiscard]] PinholeCamera scaled(int new_width, int new_height) const;
};

inline PinholeCamera PinholeCamera::scaled(int new_width, int new_height) const {
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  return {new_width, new_height, fx * sx, fy * sy, (cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5};
}

/// One RGB-D observation. Colour and depth may have different resolutions; the
/// depth camera's frame is the frame's reference ("camera") frame.
struct RgbdFrame {
  cv::Mat color;  ///< CV_8UC3, BGR
  cv::Mat depth;  ///< CV_32FC1 [m], 0 = no measurement
  PinholeCamera color_camera;
  PinholeCamera depth_camera;
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();  ///< depth -> colour extrinsics
  double stamp_s = 0;                                               ///< acquisition time [s]
  std::optional<Eigen::Isometry3d> T_world_camera_gt;               ///< ground truth (depth camera -> world)
  std::string source;       ///< e.g. "synthetic:corridor", "tum:/path"
  std::uint64_t index = 0;  ///< frame index within the sequence
};

/// A camera pose with its timestamp, e.g. one trajectory sample.
struct PoseStamped {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  double stamp_s = 0;
  bool valid = true;   ///< false: the estimator failed for this frame
  std::string status;  ///< why, when not valid
};

/// Relative motion between two frames: T_ref_cur maps points of `cur` into `ref`.
struct RelativePose {
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();
  std::uint64_t ref_seq = 0;
  std::uint64_t cur_seq = 0;
  bool up_to_scale = false;  ///< translation is a unit direction (SFM)
  bool valid = true;
  std::string status;
  int inliers = 0;
  double residual = 0;  ///< method-specific RMS residual
};

/// A point cloud in a named frame, optionally coloured and with normals.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;             ///< empty or same size as points
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< RGB; empty or same size
  std::string frame = "world";
};

/// A triangle mesh (indexed), e.g. from the TSDF map.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< per vertex; may be empty
};

}  // namespace rgbdflow

RGBDFLOW_PAYLOAD(rgbdflow::RgbdFrame, "RgbdFrame");
RGBDFLOW_PAYLOAD(rgbdflow::PoseStamped, "PoseStamped");
RGBDFLOW_PAYLOAD(rgbdflow::RelativePose, "RelativePose");
RGBDFLOW_PAYLOAD(rgbdflow::PointCloud, "PointCloud");
RGBDFLOW_PAYLOAD(rgbdflow::TriangleMesh, "TriangleMesh");
