// Lossless coding of 16-bit depth images, the kept frames' depth (frame_store.hpp):
// LOCO-I / JPEG-LS (Weinberger, Seroussi & Sapiro, IEEE TIP 2000), one pass each way.
// Each pixel is predicted by the median edge detector from its left, upper and upper-left
// neighbours (Eq. (2) there); the residual, mapped to a non-negative integer, is written
// as a Golomb-Rice code whose parameter k follows the running mean residual of the
// pixel's context (the bit length of the local gradient; k = floor(log2(mean)), Eq. (8)
// there with N fixed). Where the three neighbours are equal (flat depth, missing depth)
// the run mode codes the number of following pixels equal to them (an Elias gamma code
// here, JPEG-LS's adaptive run code simplified). On 640x480 depth about a third of the
// CPU of a zlib PNG at about its size (docs/benchmarks/main-job.md).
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
/// when the bytes end before the image does.
cv::Mat decode_depth16(const std::vector<std::uint8_t>& bytes, cv::Size size);

}  // namespace rgbdflow::vdb
