// Lossless coding of 16-bit depth images, the kept frames' depth (frame_store.hpp):
// JPEG-LS (ISO/IEC 14495-1, LOCO-I: median edge prediction, context-adaptive
// Golomb-Rice codes, run mode) through CharLS, its reference implementation (Debian's
// libcharls-dev). On 640x480 depth a fraction of the CPU of a zlib PNG at about its
// size (docs/benchmarks/main-job.md).
//
//   const std::vector<std::uint8_t> bytes = encode_depth16(d16);   // CV_16UC1
//   const cv::Mat back = decode_depth16(bytes, d16.size());         // == d16, bit for bit
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace rgbdflow::vdb {

/// Encodes a CV_16UC1 image (any values 0..65535); throws std::invalid_argument on
/// another type.
std::vector<std::uint8_t> encode_depth16(const cv::Mat& depth16);

/// Decodes what encode_depth16 wrote for an image of `size`; throws std::runtime_error
/// when the bytes are not a complete JPEG-LS image of that size and type.
cv::Mat decode_depth16(const std::vector<std::uint8_t>& bytes, cv::Size size);

}  // namespace rgbdflow::vdb
