// The intrinsics YAML the RGB-D sources read and `rgbdflow calibrate` writes.
//
//   width: 640          # flat keys: one camera for both colour and depth
//   height: 480         #   (the format of kitchen-50's camera.yaml)
//   fx: 585.0
//   fy: 585.0
//   cx: 320.0
//   cy: 240.0
//   depth_scale: 1000.0 # optional: raw 16-bit value / depth_scale = metres
//   color:              # optional sections override the flat keys per camera
//     { width, height, fx, fy, cx, cy, distortion: [k1, k2, p1, p2, k3] }
//   depth: { ... }      # the depth (infrared) camera
//   T_color_depth: [16 numbers, row-major 4x4]   # optional depth -> colour extrinsics
//   rms_px: ...         # optional calibration residuals (informational)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/io/io_result.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::io {

struct CameraCalibration {
  PinholeCamera color;
  PinholeCamera depth;
  std::vector<double> color_distortion;  ///< OpenCV order k1 k2 p1 p2 [k3 ...]; may be empty
  std::vector<double> depth_distortion;
  std::optional<Eigen::Isometry3d> T_color_depth;
  std::optional<double> depth_scale;   ///< raw units per metre
  std::optional<double> color_rms_px;  ///< reprojection RMS of the calibration
  std::optional<double> depth_rms_px;
  std::optional<double> stereo_rms_px;
};

struct CameraReadResult : IoResult {
  CameraCalibration calibration;
};

CameraReadResult read_camera_yaml(const std::string& path);
/// Writes flat keys (the depth camera, or colour if depth is unset) plus sections.
IoResult write_camera_yaml(const std::string& path, const CameraCalibration& calibration,
                           const std::string& comment = "");

/// TUM RGB-D colour intrinsics (640x480): "fr1", "fr2", "fr3"; nullopt otherwise.
std::optional<PinholeCamera> tum_preset(const std::string& name);

}  // namespace rgbdflow::io
