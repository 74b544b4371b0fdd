// One RGB-D observation: colour and depth images with their cameras, the
// depth-to-colour extrinsics and, when the dataset has it, the ground-truth pose.
// Includes the camera, pose and cloud headers (the whole camera/pose/cloud layer).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/cloud.hpp"
#include "rgbdflow/types/pose.hpp"

namespace rgbdflow {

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

}  // namespace rgbdflow
