// Reader of TUM RGB-D benchmark directories: rgb.txt and depth.txt ("timestamp
// file"), optional groundtruth.txt ("timestamp tx ty tz qx qy qz qw", camera to
// world), '#' comments. Colour and depth are associated by nearest timestamp
// (associate.py); ground truth is interpolated (slerp) at the colour timestamp.
// Every data problem names the file and, for list entries, the list file and line.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rgbdflow/io/camera_yaml.hpp"
#include "rgbdflow/io/io_result.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::io {

struct TumOptions {
  double tolerance_s = 0.02;    ///< max |t_rgb - t_depth| for association [s] (also gt endpoints)
  double depth_scale = 0;       ///< raw units per metre; 0: camera file's depth_scale, else 5000
  std::string camera_file;      ///< intrinsics YAML; "": <dir>/camera.yaml when present
  std::string preset = "auto";  ///< auto | fr1 | fr2 | fr3; auto: camera file, else "freiburgN" in the path
  double depth_max_m = 10.0;    ///< depth beyond this becomes 0 (missing) [m]; raw 0 and 65535 are missing
  bool skip_malformed = false;  ///< malformed list lines become warnings instead of errors
};

struct TumListEntry {
  double stamp_s = 0;
  std::string file;  ///< as written, relative to the dataset directory
  int line = 0;      ///< 1-based line in the list file
};

struct TumListResult : IoResult {
  std::vector<TumListEntry> entries;
};
/// Reads rgb.txt / depth.txt; timestamps must be strictly increasing.
TumListResult read_tum_list(const std::string& path, bool skip_malformed = false);

struct TumFrameRef {
  TumListEntry rgb;
  TumListEntry depth;
};

struct TumFrameResult : IoResult {
  RgbdFrame frame;
};

class TumReader {
 public:
  /// Parses the list files and intrinsics; the result says what went wrong.
  IoResult open(const std::string& dir, const TumOptions& options);

  [[nodiscard]] std::size_t size() const { return frames_.size(); }
  [[nodiscard]] const std::vector<TumFrameRef>& frames() const { return frames_; }
  [[nodiscard]] const std::vector<TimedPose>& ground_truth() const { return gt_; }
  [[nodiscard]] const CameraCalibration& calibration() const { return calibration_; }
  [[nodiscard]] double depth_scale() const { return depth_scale_; }

  /// Loads frame i: colour (BGR), depth in metres, ground truth when available.
  /// Checks decoding, 16-bit depth, sizes against the intrinsics and the first frame.
  TumFrameResult load(std::size_t i);

 private:
  std::string dir_;
  TumOptions options_;
  std::vector<TumFrameRef> frames_;
  std::vector<TimedPose> gt_;
  CameraCalibration calibration_;
  double depth_scale_ = 5000;
  cv::Size color_size_;  ///< of the first loaded frame
  cv::Size depth_size_;
};

}  // namespace rgbdflow::io
