// Lossless 16-bit depth coding through CharLS, the JPEG-LS (LOCO-I) reference library.
#include "rgbdflow/tsdf/depth_codec.hpp"

#include <charls/charls.h>

#include <stdexcept>
#include <string>

namespace rgbdflow::vdb {

std::vector<std::uint8_t> encode_depth16(const cv::Mat& depth16) {
  if (depth16.type() != CV_16UC1)
    throw std::invalid_argument("encode_depth16: expected a CV_16UC1 image, got type " +
                                std::to_string(depth16.type()));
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

cv::Mat decode_depth16(const std::vector<std::uint8_t>& bytes, cv::Size size) {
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

}  // namespace rgbdflow::vdb
