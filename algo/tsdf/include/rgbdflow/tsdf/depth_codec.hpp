// Lossless coding of 16-bit depth images, the kept frames' depth (frame_store.hpp):
//
// - DepthCodec::kZstd (default): the image's width and height, then each row as
//   differences to its left neighbour (wrapping 16-bit arithmetic, native byte order)
//   compressed by Zstandard at level 1 (Debian's libzstd-dev). The differences of a
//   surface are small and repeat; zstd's matches and entropy coding take both.
// - DepthCodec::kJpegLs: JPEG-LS (ISO/IEC 14495-1, LOCO-I: median edge prediction,
//   context-adaptive Golomb-Rice codes, run mode) through CharLS, its reference
//   implementation (Debian's libcharls-dev).
//
// On kitchen-300's Kinect depth in the store's 0.2 mm units, keeping a frame with the
// first takes half the CPU of the second (its colour JPEG included) in 21 % fewer bytes
// (docs/benchmarks/main-job.md, "Keeping the fused frames"). The bytes are an in-memory
// format, not a file format.
//
//   const std::vector<std::uint8_t> bytes = encode_depth16(d16);   // CV_16UC1
//   const cv::Mat back = decode_depth16(bytes, d16.size());         // == d16, bit for bit
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace rgbdflow::vdb {

enum class DepthCodec {
  kZstd,    ///< row differences + Zstandard level 1
  kJpegLs,  ///< JPEG-LS through CharLS
};

/// Encodes a CV_16UC1 image (any values 0..65535); throws std::invalid_argument on
/// another type.
std::vector<std::uint8_t> encode_depth16(const cv::Mat& depth16, DepthCodec codec = DepthCodec::kZstd);

/// Decodes what encode_depth16 wrote with `codec` for an image of `size`; throws
/// std::runtime_error when the bytes are not a complete image of that size and type.
cv::Mat decode_depth16(const std::vector<std::uint8_t>& bytes, cv::Size size,
                       DepthCodec codec = DepthCodec::kZstd);

}  // namespace rgbdflow::vdb
