#include "image_codec.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

namespace rgbdflow::dds {

namespace {

const char* raw_name(int type) {
  switch (type) {
    case CV_8UC3:
      return "bgr8";
    case CV_8UC1:
      return "mono8";
    case CV_32FC1:
      return "32FC1";
    case CV_16UC1:
      return "16UC1";
    default:
      return nullptr;
  }
}

cv::Mat metres_to_mm(const cv::Mat& depth_m) {
  cv::Mat mm(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* s = depth_m.ptr<float>(r);
    auto* d = mm.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float v = s[c] * 1000.0f;
      d[c] = (std::isfinite(v) && v > 0.0f) ? static_cast<std::uint16_t>(std::min(v + 0.5f, 65535.0f)) : 0;
    }
  }
  return mm;
}

void set_raw(const cv::Mat& mat, const char* encoding, msgs::Image& meta, ImageBytes& out) {
  meta.encoding(encoding);
  meta.step(static_cast<std::uint32_t>(mat.cols * mat.elemSize()));
  out.pixels = mat;  // shares the buffer
}

}  // namespace

int raw_pixel_type(const std::string& encoding) {
  if (encoding == "bgr8") return CV_8UC3;
  if (encoding == "mono8") return CV_8UC1;
  if (encoding == "32FC1") return CV_32FC1;
  if (encoding == "16UC1") return CV_16UC1;
  return -1;
}

void encode_image_view(const cv::Mat& mat, const std::string& encoding, int jpeg_quality, msgs::Image& meta,
                       ImageBytes& out) {
  meta.width(static_cast<std::uint32_t>(mat.cols));
  meta.height(static_cast<std::uint32_t>(mat.rows));
  meta.depth_scale(0.0);
  meta.data().clear();
  out.pixels.release();
  out.bytes.clear();
  if (mat.empty()) {
    meta.encoding("");
    meta.step(0);
    return;
  }
  const char* raw = raw_name(mat.type());
  if (raw == nullptr)
    throw std::invalid_argument("image pixel type " + std::to_string(mat.type()) + " has no DDS encoding");
  if (encoding == "raw" || encoding == raw) {
    set_raw(mat, raw, meta, out);
    return;
  }
  if (encoding == "16UC1") {
    if (mat.type() != CV_32FC1) throw std::invalid_argument("encoding 16UC1 needs a float depth image");
    meta.depth_scale(0.001);
    set_raw(metres_to_mm(mat), "16UC1", meta, out);
    return;
  }
  if (encoding != "jpeg" && encoding != "png")
    throw std::invalid_argument("unknown image encoding '" + encoding + "'");
  cv::Mat src = mat;
  if (mat.type() == CV_32FC1) {
    if (encoding == "jpeg")
      throw std::invalid_argument("a depth image cannot be sent as jpeg (lossy); use png");
    src = metres_to_mm(mat);
    meta.depth_scale(0.001);
  } else if (mat.type() == CV_16UC1 && encoding == "jpeg") {
    throw std::invalid_argument("a 16-bit image cannot be sent as jpeg; use png");
  }
  std::vector<int> params;
  if (encoding == "jpeg")
    params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  else
    params = {cv::IMWRITE_PNG_COMPRESSION, 1};  // fast: ~2x smaller depth, few ms
  if (!cv::imencode(encoding == "jpeg" ? ".jpg" : ".png", src, out.bytes, params))
    throw std::invalid_argument("cv::imencode failed for " + encoding);
  meta.encoding(encoding);
  meta.step(0);
}

void copy_bytes(const ImageBytes& in, std::vector<std::uint8_t>& out) {
  if (in.pixels.empty()) {
    out = in.bytes;
    return;
  }
  const std::size_t row = in.pixels.cols * in.pixels.elemSize();
  out.resize(row * in.pixels.rows);
  if (in.pixels.isContinuous()) {
    std::memcpy(out.data(), in.pixels.data, row * in.pixels.rows);
  } else {
    for (int r = 0; r < in.pixels.rows; ++r) std::memcpy(out.data() + r * row, in.pixels.ptr(r), row);
  }
}

void encode_image(const cv::Mat& mat, const std::string& encoding, int jpeg_quality, msgs::Image& out) {
  ImageBytes b;
  encode_image_view(mat, encoding, jpeg_quality, out, b);
  if (b.pixels.empty())
    out.data() = std::move(b.bytes);
  else
    copy_bytes(b, out.data());
}

cv::Mat decode_image_view(const msgs::Image& meta, const ImageBytes& in, bool float_depth) {
  if (meta.encoding().empty() || in.size() == 0) return {};
  cv::Mat m;
  if (meta.encoding() == "jpeg" || meta.encoding() == "png") {
    m = cv::imdecode(in.bytes, cv::IMREAD_UNCHANGED);
    if (m.empty()) throw std::invalid_argument("cannot decode " + meta.encoding() + " image");
  } else {
    const int type = raw_pixel_type(meta.encoding());
    if (type < 0) throw std::invalid_argument("unknown image encoding '" + meta.encoding() + "'");
    const std::size_t expected = static_cast<std::size_t>(meta.width()) * CV_ELEM_SIZE(type) * meta.height();
    if (in.pixels.empty() || in.size() != expected || in.pixels.type() != type)
      throw std::invalid_argument("image data has " + std::to_string(in.size()) + " bytes, expected " +
                                  std::to_string(expected));
    m = in.pixels;
  }
  if (float_depth && meta.depth_scale() > 0 && m.type() == CV_16UC1) {
    cv::Mat f;
    m.convertTo(f, CV_32FC1, meta.depth_scale());
    return f;
  }
  return m;
}

cv::Mat decode_image(const msgs::Image& in, bool float_depth) {
  if (in.encoding().empty() || in.data().empty()) return {};
  ImageBytes b;
  const int type = raw_pixel_type(in.encoding());
  if (type >= 0 &&
      in.data().size() == static_cast<std::size_t>(in.width()) * CV_ELEM_SIZE(type) * in.height()) {
    b.pixels = cv::Mat(static_cast<int>(in.height()), static_cast<int>(in.width()), type);
    std::memcpy(b.pixels.data, in.data().data(), in.data().size());
  } else {
    b.bytes = in.data();  // compressed, or a size error reported by decode_image_view
  }
  return decode_image_view(in, b, float_depth);
}

}  // namespace rgbdflow::dds
