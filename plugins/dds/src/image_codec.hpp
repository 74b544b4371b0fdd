// cv::Mat <-> rgbdflow::msgs::Image, raw or compressed (OpenCV imencode/imdecode).
//
// Two forms: encode_image / decode_image fill or read the IDL sample's `data` vector
// (one copy of the pixels); encode_image_view / decode_image_view keep the pixels
// outside the sample in an ImageBytes (a cv::Mat sharing the frame's buffer, or the
// compressed bytes), for the direct serializers of direct_types.hpp (no copy).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rgbdflow_msgs/Image.h"

namespace rgbdflow::dds {

/// The bytes of an Image's `data` sequence, held outside the IDL sample: either the
/// pixels of a raw encoding (rows in order; may be a non-continuous ROI) or encoded bytes.
struct ImageBytes {
  cv::Mat pixels;                   ///< raw encodings (bgr8, mono8, 32FC1, 16UC1)
  std::vector<std::uint8_t> bytes;  ///< jpeg / png streams, or raw data of an unexpected size
  [[nodiscard]] std::size_t size() const {
    return !pixels.empty() ? pixels.total() * pixels.elemSize() : bytes.size();
  }
};

/// OpenCV type of a raw encoding ("bgr8", "mono8", "32FC1", "16UC1"), -1 otherwise.
int raw_pixel_type(const std::string& encoding);

/// Fills every member of `meta` but `data` (width, height, encoding, step, depth_scale)
/// and puts the bytes in `out`. A raw encoding shares `mat`'s buffer (no copy).
/// encoding: "raw" (keeps the pixel type: bgr8, mono8, 32FC1, 16UC1), "jpeg", "png",
/// "16UC1" (float metres -> uint16 millimetres). A float depth image sent as png is
/// first converted to 16UC1 millimetres (depth_scale 0.001). Throws std::invalid_argument
/// for a pixel type the encoding cannot carry.
void encode_image_view(const cv::Mat& mat, const std::string& encoding, int jpeg_quality, msgs::Image& meta,
                       ImageBytes& out);
/// Copies the bytes into an IDL `data` sequence (rows of a non-continuous Mat in order).
void copy_bytes(const ImageBytes& in, std::vector<std::uint8_t>& out);
/// encode_image_view with the bytes copied into `out.data()`.
void encode_image(const cv::Mat& mat, const std::string& encoding, int jpeg_quality, msgs::Image& out);

/// Decodes an Image whose bytes are in `in` (a raw `pixels` Mat is returned as is, no
/// copy); depth in millimetres (depth_scale > 0) comes back as CV_32FC1 metres when
/// `float_depth`. Throws std::invalid_argument for an unknown encoding or bad size.
cv::Mat decode_image_view(const msgs::Image& meta, const ImageBytes& in, bool float_depth);
/// Same for an IDL sample carrying its own `data`.
cv::Mat decode_image(const msgs::Image& in, bool float_depth);

}  // namespace rgbdflow::dds
