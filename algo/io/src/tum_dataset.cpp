// TUM RGB-D directory reader: list files, association, intrinsics, frame loading.
#include "rgbdflow/io/tum_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "tokenize.hpp"

namespace rgbdflow::io {
namespace fs = std::filesystem;

TumListResult read_tum_list(const std::string& path, bool skip_malformed) {
  TumListResult r;
  std::ifstream in(path);
  if (!in) {
    r.ok = false;
    r.error = where(path, 0, fs::exists(path) ? "cannot open for reading" : "no such file");
    return r;
  }
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_blank_or_comment(line)) continue;
    const auto f = split_fields(line);
    double t = 0;
    std::string problem;
    if (f.size() != 2)
      problem = "expected 'timestamp filename', got " + std::to_string(f.size()) + " fields";
    else if (!parse_double(f[0], t))
      problem = "timestamp '" + f[0] + "' is not a number";
    if (!problem.empty()) {
      if (!skip_malformed) {
        r.ok = false;
        r.error = where(path, line_no, problem);
        return r;
      }
      r.warnings.push_back(where(path, line_no, problem + " (line skipped)"));
      continue;
    }
    if (!r.entries.empty() && t <= r.entries.back().stamp_s) {
      r.ok = false;
      r.error = where(path, line_no,
                      "timestamps not strictly increasing (" + f[0] + " after line " +
                          std::to_string(r.entries.back().line) + ")");
      return r;
    }
    r.entries.push_back({t, f[1], line_no});
  }
  return r;
}

IoResult TumReader::open(const std::string& dir, const TumOptions& options) {
  dir_ = dir;
  options_ = options;
  frames_.clear();
  gt_.clear();
  color_size_ = depth_size_ = cv::Size();
  IoResult result;
  if (!fs::is_directory(dir))
    return IoResult::failure(where(dir, 0, "not a directory (expected a TUM RGB-D folder)"));

  const std::string rgb_path = (fs::path(dir) / "rgb.txt").string();
  const std::string depth_path = (fs::path(dir) / "depth.txt").string();
  const TumListResult rgb = read_tum_list(rgb_path, options.skip_malformed);
  if (!rgb) return IoResult::failure(rgb.error);
  const TumListResult depth = read_tum_list(depth_path, options.skip_malformed);
  if (!depth) return IoResult::failure(depth.error);
  result.warnings.insert(result.warnings.end(), rgb.warnings.begin(), rgb.warnings.end());
  result.warnings.insert(result.warnings.end(), depth.warnings.begin(), depth.warnings.end());

  const std::string gt_path = (fs::path(dir) / "groundtruth.txt").string();
  if (fs::exists(gt_path)) {
    TrajectoryReadOptions o;
    o.require_sorted = true;
    o.skip_malformed = options.skip_malformed;
    const TrajectoryReadResult gt = read_tum_trajectory(gt_path, o);
    if (!gt) return IoResult::failure(gt.error);
    gt_ = gt.poses;
    result.warnings.insert(result.warnings.end(), gt.warnings.begin(), gt.warnings.end());
  }

  // Intrinsics: explicit file, then <dir>/camera.yaml, then a preset.
  std::string cam_file = options.camera_file;
  if (cam_file.empty() && options.preset == "auto" && fs::exists(fs::path(dir) / "camera.yaml"))
    cam_file = (fs::path(dir) / "camera.yaml").string();
  calibration_ = {};
  if (!cam_file.empty()) {
    const CameraReadResult cam = read_camera_yaml(cam_file);
    if (!cam) return IoResult::failure(cam.error);
    calibration_ = cam.calibration;
  } else {
    std::string preset = options.preset;
    if (preset == "auto") {
      const std::string p = fs::absolute(dir).string();
      for (const char* n : {"1", "2", "3"})
        if (p.find(std::string("freiburg") + n) != std::string::npos) preset = std::string("fr") + n;
    }
    const auto cam = tum_preset(preset);
    if (!cam)
      return IoResult::failure(where(dir, 0,
                                     preset == "auto"
                                         ? "no intrinsics: no camera.yaml in the folder and no 'freiburgN' "
                                           "in its name; set camera_file or preset (fr1, fr2, fr3)"
                                         : "unknown intrinsics preset '" + preset + "' (fr1, fr2, fr3)"));
    calibration_.color = calibration_.depth = *cam;
  }
  depth_scale_ = options.depth_scale > 0 ? options.depth_scale : calibration_.depth_scale.value_or(5000.0);

  std::vector<double> ta, tb;
  for (const auto& e : rgb.entries) ta.push_back(e.stamp_s);
  for (const auto& e : depth.entries) tb.push_back(e.stamp_s);
  for (const auto& [i, j] : associate(ta, tb, 0.0, options.tolerance_s))
    frames_.push_back({rgb.entries[i], depth.entries[j]});
  if (frames_.empty())
    return IoResult::failure(where(dir, 0,
                                   "no colour/depth pair within " + std::to_string(options.tolerance_s) +
                                       " s (rgb.txt: " + std::to_string(rgb.entries.size()) +
                                       " entries, depth.txt: " + std::to_string(depth.entries.size()) + ")"));
  return result;
}

TumFrameResult TumReader::load(std::size_t i) {
  TumFrameResult r;
  const TumFrameRef& ref = frames_.at(i);
  const std::string rgb_list = (fs::path(dir_) / "rgb.txt").string();
  const std::string depth_list = (fs::path(dir_) / "depth.txt").string();
  const std::string rgb_file = (fs::path(dir_) / ref.rgb.file).string();
  const std::string depth_file = (fs::path(dir_) / ref.depth.file).string();
  auto fail = [&](const std::string& file, const std::string& list, int line, const std::string& msg) {
    r.ok = false;
    r.error = file + " (" + list + ":" + std::to_string(line) + ", frame " + std::to_string(i) + "): " + msg;
    return r;
  };
  auto read = [&](const std::string& file, const std::string& list, int line, int flags, cv::Mat& out) {
    if (!fs::exists(file)) return fail(file, list, line, "no such file"), false;
    out = cv::imread(file, flags);
    if (out.empty())
      return fail(file, list, line, "cannot read or decode the image (corrupt or not an image)"), false;
    return true;
  };
  cv::Mat color, raw;
  if (!read(rgb_file, rgb_list, ref.rgb.line, cv::IMREAD_COLOR, color)) return r;
  if (!read(depth_file, depth_list, ref.depth.line, cv::IMREAD_UNCHANGED, raw)) return r;
  if (raw.type() != CV_16UC1)
    return fail(depth_file, depth_list, ref.depth.line,
                "depth must be a 16-bit single-channel PNG, got " + std::to_string(raw.channels()) +
                    " channel(s) of " + std::to_string(8 * static_cast<int>(raw.elemSize1())) + "-bit");
  const auto size_str = [](cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); };
  const PinholeCamera& cc = calibration_.color;
  const PinholeCamera& dc = calibration_.depth;
  if (color.size() != cv::Size(cc.width, cc.height))
    return fail(rgb_file, rgb_list, ref.rgb.line,
                "colour image is " + size_str(color.size()) + " but the intrinsics say " +
                    size_str({cc.width, cc.height}));
  if (raw.size() != cv::Size(dc.width, dc.height))
    return fail(depth_file, depth_list, ref.depth.line,
                "depth image is " + size_str(raw.size()) + " but the intrinsics say " +
                    size_str({dc.width, dc.height}));
  if (color_size_.area() == 0) {
    color_size_ = color.size();
    depth_size_ = raw.size();
  } else if (color.size() != color_size_) {
    return fail(
        rgb_file, rgb_list, ref.rgb.line,
        "colour image is " + size_str(color.size()) + ", earlier frames are " + size_str(color_size_));
  } else if (raw.size() != depth_size_) {
    return fail(depth_file, depth_list, ref.depth.line,
                "depth image is " + size_str(raw.size()) + ", earlier frames are " + size_str(depth_size_));
  }

  cv::Mat depth(raw.size(), CV_32FC1);
  const float inv_scale = static_cast<float>(1.0 / depth_scale_);
  const float max_m = static_cast<float>(options_.depth_max_m);
  for (int y = 0; y < raw.rows; ++y) {
    const auto* s = raw.ptr<std::uint16_t>(y);
    auto* d = depth.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x) {
      const std::uint16_t v = s[x];
      const float z = v * inv_scale;
      d[x] = (v == 0 || v == 65535 || z > max_m) ? 0.0f : z;
    }
  }
  RgbdFrame& f = r.frame;
  f.color = color;
  f.depth = depth;
  f.color_camera = cc;
  f.depth_camera = dc;
  f.T_color_depth = calibration_.T_color_depth.value_or(Eigen::Isometry3d::Identity());
  f.stamp_s = ref.rgb.stamp_s;
  f.index = i;
  f.source = "tum:" + dir_;
  if (!gt_.empty()) {
    // Outside the ground-truth time span (beyond the tolerance) the frame has none.
    f.T_world_camera_gt = interpolate_pose(gt_, f.stamp_s, options_.tolerance_s, 0.0);
  }
  return r;
}

}  // namespace rgbdflow::io
