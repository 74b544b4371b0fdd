// Checkerboard calibration: findChessboardCorners + cornerSubPix per image,
// calibrateCamera per camera (colour, infrared), stereoCalibrate for the
// depth(infrared) -> colour extrinsics. Produces the io::CameraCalibration written
// as the intrinsics YAML the RGB-D sources read.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rgbdflow/io/camera_yaml.hpp"

namespace rgbdflow::calib {

struct BoardOptions {
  int cols = 9;             ///< inner corners along a row
  int rows = 6;             ///< inner corners along a column
  double square_m = 0.025;  ///< square side [m]
};

struct CalibOptions {
  BoardOptions board;
  bool fix_k3 = true;             ///< k3 = 0 (the usual choice for RGB-D cameras)
  bool zero_tangent = false;      ///< p1 = p2 = 0
  int min_views = 4;              ///< images with a detected board needed
  int subpix_half_window_px = 5;  ///< cornerSubPix window half-size
};

/// One image's detection. `found` false: no (complete) board in it.
struct Detection {
  std::string name;  ///< image file stem, used to pair colour and infrared views
  bool found = false;
  std::vector<cv::Point2f> corners;
};

/// 8-bit grey view of any image (16-bit infrared is stretched to its range).
cv::Mat to_gray8(const cv::Mat& image);
Detection detect_board(const cv::Mat& image, const std::string& name, const CalibOptions& options);

struct CameraResult {
  bool ok = false;
  std::string error;
  PinholeCamera camera;
  std::vector<double> distortion;  ///< k1 k2 p1 p2 k3
  double rms_px = 0;               ///< overall reprojection RMS
  cv::Size image_size;
  std::vector<Detection> detections;    ///< every image, found or not
  std::vector<double> per_view_rms_px;  ///< of the views used, in detection order
};
/// Calibrates one camera from its images (all of one size, else an error naming the file).
CameraResult calibrate_camera(const std::vector<cv::Mat>& images, const std::vector<std::string>& names,
                              const CalibOptions& options);

struct StereoResult {
  bool ok = false;
  std::string error;
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();  ///< depth(IR) -> colour
  double rms_px = 0;
  int pairs = 0;
};
/// Extrinsics between two calibrated cameras from the views where both found the
/// board, paired by image name (file stem). Intrinsics stay fixed.
StereoResult calibrate_stereo(const CameraResult& color, const CameraResult& depth,
                              const CalibOptions& options);

/// Images of a folder (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm), sorted by name, read
/// unchanged. `error` names the first file that does not decode.
struct ImageFolder {
  bool ok = true;
  std::string error;
  std::vector<cv::Mat> images;
  std::vector<std::string> names;  ///< file stems
};
ImageFolder load_image_folder(const std::string& dir);

/// Synthetic checkerboard image for tests and demos: the board (with a white
/// margin of one square) at T_camera_board, seen by `camera`, anti-aliased by
/// supersampling `supersample`× and area averaging. Background grey.
cv::Mat render_checkerboard(const PinholeCamera& camera, const Eigen::Isometry3d& T_camera_board,
                            const BoardOptions& board, int supersample = 4);

}  // namespace rgbdflow::calib
