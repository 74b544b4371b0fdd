// cv::Mat <-> rgbdflow::msgs::Image, raw or compressed (OpenCV imencode/imdecode).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "rgbdflow_msgs/Image.h"

namespace rgbdflow::dds {

/// Encodes `mat` into `out` (data, width, height, encoding, step, depth_scale).
/// encoding: "raw" (keeps the pixel type: bgr8, mono8, 32FC1, 16UC1), "jpeg", "png",
/// "16UC1" (float metres -> uint16 millimetres). A float depth image sent as png is
/// first converted to 16UC1 millimetres (depth_scale 0.001). Throws std::invalid_argument
/// for a pixel type the encoding cannot carry.
void encode_image(const cv::Mat& mat, const std::string& encoding, int jpeg_quality, msgs::Image& out);
/// Decodes an Image; depth in millimetres (depth_scale > 0) comes back as CV_32FC1 metres
/// when `float_depth`. Throws std::invalid_argument for an unknown encoding or bad size.
cv::Mat decode_image(const msgs::Image& in, bool float_depth);

}  // namespace rgbdflow::dds
