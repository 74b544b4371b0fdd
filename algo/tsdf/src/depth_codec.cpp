// Lossless 16-bit depth coding: row differences + Zstandard, or JPEG-LS through CharLS.
#include "rgbdflow/tsdf/depth_codec.hpp"

#include <charls/charls.h>
#include <zstd.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace rgbdflow::vdb {

namespace {

constexpr int kZstdLevel = 1;
constexpr std::size_t kHeader = 2 * sizeof(std::uint32_t);  // width, height (native byte order)

std::vector<std::uint8_t> encode_jpegls(const cv::Mat& depth16) {
  charls::jpegls_encoder encoder;
  encoder.frame_info(
      {static_cast<std::uint32_t>(depth16.cols), static_cast<std::uint32_t>(depth16.rows), 16, 1});
  std::vector<std::uint8_t> bytes(encoder.estimated_destination_size());
  encoder.destination(bytes);
  const std::size_t n = encoder.encode(depth16.data, depth16.step[0] * static_cast<std::size_t>(depth16.rows),
                                       static_cast<std::uint32_t>(depth16.step[0]));
  bytes.resize(n);
  return bytes;
}

cv::Mat decode_jpegls(const std::vector<std::uint8_t>& bytes, cv::Size size) {
  // A complete stream ends with the end-of-image marker. Without this test a cut-short
  // stream still fails, but CharLS takes seconds to find out (4.7 s for a 64x48 image).
  if (bytes.size() < 4 || bytes[bytes.size() - 2] != 0xFF || bytes.back() != 0xD9)
    throw std::runtime_error(
        "decode_depth16: not a complete JPEG-LS depth image: no end-of-image marker (cut short?)");
  try {
    const charls::jpegls_decoder decoder(bytes, true);
    const charls::frame_info f = decoder.frame_info();
    if (f.width != static_cast<std::uint32_t>(size.width) ||
        f.height != static_cast<std::uint32_t>(size.height) || f.bits_per_sample != 16 ||
        f.component_count != 1)
      throw std::runtime_error("decode_depth16: the stream holds a " + std::to_string(f.width) + "x" +
                               std::to_string(f.height) + " image of " + std::to_string(f.component_count) +
                               "x" + std::to_string(f.bits_per_sample) + " bits, expected " +
                               std::to_string(size.width) + "x" + std::to_string(size.height) +
                               " 16-bit depth");
    cv::Mat out(size, CV_16UC1);
    decoder.decode(out.data, out.step[0] * static_cast<std::size_t>(out.rows),
                   static_cast<std::uint32_t>(out.step[0]));
    return out;
  } catch (const charls::jpegls_error& e) {
    throw std::runtime_error(std::string("decode_depth16: not a complete JPEG-LS depth image: ") + e.what());
  }
}

std::vector<std::uint8_t> encode_zstd(const cv::Mat& depth16) {
  const auto w = static_cast<std::size_t>(depth16.cols);
  std::vector<std::uint16_t> diff(w * static_cast<std::size_t>(depth16.rows));
  for (int v = 0; v < depth16.rows; ++v) {
    const std::uint16_t* in = depth16.ptr<std::uint16_t>(v);
    std::uint16_t* out = diff.data() + static_cast<std::size_t>(v) * w;
    std::uint16_t left = 0;
    for (std::size_t u = 0; u < w; ++u) {
      out[u] = static_cast<std::uint16_t>(in[u] - left);
      left = in[u];
    }
  }
  const std::size_t raw = diff.size() * sizeof(std::uint16_t);
  std::vector<std::uint8_t> bytes(kHeader + ZSTD_compressBound(raw));
  const std::uint32_t size[2] = {static_cast<std::uint32_t>(depth16.cols),
                                 static_cast<std::uint32_t>(depth16.rows)};
  std::memcpy(bytes.data(), size, kHeader);
  const std::size_t n =
      ZSTD_compress(bytes.data() + kHeader, bytes.size() - kHeader, diff.data(), raw, kZstdLevel);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("encode_depth16: zstd: ") + ZSTD_getErrorName(n));
  bytes.resize(kHeader + n);
  return bytes;
}

cv::Mat decode_zstd(const std::vector<std::uint8_t>& bytes, cv::Size size) {
  const auto expected = [&] {
    return std::to_string(size.width) + "x" + std::to_string(size.height) + " 16-bit depth";
  };
  const std::size_t raw = static_cast<std::size_t>(size.area()) * sizeof(std::uint16_t);
  std::uint32_t held[2] = {0, 0};
  if (bytes.size() < kHeader ||
      ZSTD_getFrameContentSize(bytes.data() + kHeader, bytes.size() - kHeader) != raw)
    throw std::runtime_error("decode_depth16: not a zstd depth image of " + expected());
  std::memcpy(held, bytes.data(), kHeader);
  if (held[0] != static_cast<std::uint32_t>(size.width) || held[1] != static_cast<std::uint32_t>(size.height))
    throw std::runtime_error("decode_depth16: the stream holds a " + std::to_string(held[0]) + "x" +
                             std::to_string(held[1]) + " image, expected " + expected());
  cv::Mat out(size, CV_16UC1);
  const std::size_t n = ZSTD_decompress(out.data, raw, bytes.data() + kHeader, bytes.size() - kHeader);
  if (ZSTD_isError(n) || n != raw)
    throw std::runtime_error("decode_depth16: not a complete zstd depth image of " + expected() +
                             (ZSTD_isError(n) ? std::string(": ") + ZSTD_getErrorName(n) : std::string()));
  for (int v = 0; v < out.rows; ++v) {
    std::uint16_t* row = out.ptr<std::uint16_t>(v);
    std::uint16_t left = 0;
    for (int u = 0; u < out.cols; ++u) {
      left = static_cast<std::uint16_t>(left + row[u]);
      row[u] = left;
    }
  }
  return out;
}

}  // namespace

std::vector<std::uint8_t> encode_depth16(const cv::Mat& depth16, DepthCodec codec) {
  if (depth16.type() != CV_16UC1)
    throw std::invalid_argument("encode_depth16: expected a CV_16UC1 image, got type " +
                                std::to_string(depth16.type()));
  return codec == DepthCodec::kJpegLs ? encode_jpegls(depth16) : encode_zstd(depth16);
}

cv::Mat decode_depth16(const std::vector<std::uint8_t>& bytes, cv::Size size, DepthCodec codec) {
  return codec == DepthCodec::kJpegLs ? decode_jpegls(bytes, size) : decode_zstd(bytes, size);
}

}  // namespace rgbdflow::vdb
