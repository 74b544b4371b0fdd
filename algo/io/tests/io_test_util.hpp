// Helpers of the data tests: a temporary directory and a tiny TUM RGB-D folder.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace rgbdflow::test {

/// A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rgbdflow_data_XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
}

/// n frames of 8x6 px at 10 Hz from t0 = 1.0 s; depth raw = 1000 + 100 i (depth
/// scale 1000 → 1.0 + 0.1 i m) with a 0 and a 65535 pixel; ground truth at 5 Hz
/// (every other frame time) moving along x at 1 m/s with yaw 0.5 rad/s.
inline void write_tiny_tum(const std::string& dir, int n = 5) {
  std::filesystem::create_directories(dir + "/rgb");
  std::filesystem::create_directories(dir + "/depth");
  std::string rgb = "# colour images\n# timestamp filename\n", depth = "# depth\n", gt = "# ground truth\n";
  for (int i = 0; i < n; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    cv::Mat c(6, 8, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    cv::imwrite(dir + "/rgb/" + name, c);
    cv::Mat d(6, 8, CV_16UC1, cv::Scalar(1000 + 100 * i));
    d.at<std::uint16_t>(0, 0) = 0;
    d.at<std::uint16_t>(0, 1) = 65535;
    cv::imwrite(dir + "/depth/" + name, d);
    char line[128];
    std::snprintf(line, sizeof(line), "%.6f rgb/%s\n", 1.0 + 0.1 * i, name);
    rgb += line;
    std::snprintf(line, sizeof(line), "%.6f depth/%s\n", 1.0 + 0.1 * i + 0.004, name);
    depth += line;
  }
  for (int k = 0; k <= n / 2 + 1; ++k) {
    const double t = 1.0 + 0.2 * k, yaw = 0.5 * (t - 1.0);
    char line[160];
    std::snprintf(line, sizeof(line), "%.6f %.6f 0 0 0 0 %.12f %.12f\n", t, t - 1.0, std::sin(yaw / 2),
                  std::cos(yaw / 2));
    gt += line;
  }
  write_text(dir + "/rgb.txt", rgb);
  write_text(dir + "/depth.txt", depth);
  write_text(dir + "/groundtruth.txt", gt);
  write_text(dir + "/camera.yaml",
             "width: 8\nheight: 6\nfx: 10.0\nfy: 10.0\ncx: 3.5\ncy: 2.5\ndepth_scale: 1000.0\n");
}

/// $RGBDFLOW_TEST_DATA/kitchen-50, else /work/shared/data/kitchen-50; "" when absent.
inline std::string kitchen50() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("RGBDFLOW_TEST_DATA"))
    candidates.push_back(std::string(env) + "/kitchen-50");
  candidates.push_back("/work/shared/data/kitchen-50");
  for (const auto& c : candidates)
    if (std::filesystem::exists(c + "/rgb.txt")) return c;
  return "";
}

}  // namespace rgbdflow::test
