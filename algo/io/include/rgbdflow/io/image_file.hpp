// One PNG per image, named by a pattern with the message sequence number
// ("img_%06d.png" -> img_000042.png) and the image name ({name}).
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "rgbdflow/io/io_result.hpp"

namespace rgbdflow::io {

/// Empty when `pattern` has exactly one integer conversion (%d, with flags and width)
/// and no other '%' ("%%" aside); else what is wrong with it.
std::string check_seq_pattern(const std::string& pattern);

/// The file name of image `name` ("" -> "image") at sequence number `seq`: every
/// {name} replaced, the %d formatted. `pattern` must pass check_seq_pattern.
std::string format_seq_pattern(const std::string& pattern, std::uint64_t seq, const std::string& name);

/// Writes `image` as a PNG, atomically: CV_8U / CV_16U with 1, 3 or 4 channels (BGR);
/// CV_32FC1 depth [m] is stored as 16-bit value * depth_scale. Errors name the path.
IoResult write_png(const std::string& path, const cv::Mat& image, double depth_scale);

}  // namespace rgbdflow::io
