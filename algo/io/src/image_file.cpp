// PNG files named by a sequence-number pattern.
#include "rgbdflow/io/image_file.hpp"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <regex>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/io/atomic_file.hpp"

namespace rgbdflow::io {

std::string check_seq_pattern(const std::string& pattern) {
  // Exactly one integer conversion, so that snprintf gets what it expects.
  static const std::regex conv("%[-+ 0#]*[0-9]*d");
  const std::string no_escapes = std::regex_replace(pattern, std::regex("%%"), "");
  const auto n =
      std::distance(std::sregex_iterator(no_escapes.begin(), no_escapes.end(), conv), std::sregex_iterator());
  const auto percents = std::count(no_escapes.begin(), no_escapes.end(), '%');
  if (n != 1 || percents != 1) return "'" + pattern + "' needs exactly one %d conversion (e.g. img_%06d.png)";
  return "";
}

std::string format_seq_pattern(const std::string& pattern, std::uint64_t seq, const std::string& name) {
  std::string p = pattern;
  for (std::size_t at; (at = p.find("{name}")) != std::string::npos;)
    p.replace(at, 6, name.empty() ? "image" : name);
  char buf[4096];
  std::snprintf(buf, sizeof(buf), p.c_str(), static_cast<long long>(seq));  // NOLINT: check_seq_pattern
  return buf;
}

IoResult write_png(const std::string& path, const cv::Mat& image, double depth_scale) {
  if (image.empty()) return IoResult::failure(path + ": the image is empty");
  cv::Mat out = image;
  if (out.type() == CV_32FC1) out.convertTo(out, CV_16UC1, depth_scale);
  const int depth = out.depth();
  if ((depth != CV_8U && depth != CV_16U) ||
      (out.channels() != 1 && out.channels() != 3 && out.channels() != 4))
    return IoResult::failure(path + ": PNG needs 8/16-bit with 1, 3 or 4 channels, got type " +
                             std::to_string(out.type()));
  std::vector<uchar> png;
  if (!cv::imencode(".png", out, png)) return IoResult::failure(path + ": cannot encode PNG");
  return write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace rgbdflow::io
