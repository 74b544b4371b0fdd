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

int raw_type(const std::string& encoding) {
  if (encoding == "bgr8") return CV_8UC3;
  if (encoding == "mono8") return CV_8UC1;
  if (encoding == "32FC1") return CV_32FC1;
  if (encoding == "16UC1") return CV_16UC1;
  return -1;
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

void copy_raw(const cv::Mat& mat, msgs::Image& out) {
  const std::size_t row = mat.cols * mat.elemSize();
  out.step(static_cast<std::uint32_t>(row));
  out.data().resize(row * mat.rows);
  if (mat.isContinuous()) {
    std::memcpy(out.data().data(), mat.data, row * mat.rows);
  } else {
    for (int r = 0; r < mat.rows; ++r) std::memcpy(out.data().data() + r * row, mat.ptr(r), row);
  }
}

}  // namespace

void encode_image(const cv::Mat& mat, const std::string& encoding, int jpeg_quality, msgs::Image& out) {
  out.width(static_cast<std::uint32_t>(mat.cols));
  out.height(static_cast<std::uint32_t>(mat.rows));
  out.depth_scale(0.0);
  out.data().clear();
  if (mat.empty()) {
    out.encoding("");
    out.step(0);
    return;
  }
  const char* raw = raw_name(mat.type());
  if (raw == nullptr)
    throw std::invalid_argument("image pixel type " + std::to_string(mat.type()) + " has no DDS encoding");
  if (encoding == "raw" || encoding == raw) {
    out.encoding(raw);
    copy_raw(mat, out);
    return;
  }
  if (encoding == "16UC1") {
    if (mat.type() != CV_32FC1) throw std::invalid_argument("encoding 16UC1 needs a float depth image");
    out.encoding("16UC1");
    out.depth_scale(0.001);
    copy_raw(metres_to_mm(mat), out);
    return;
  }
  if (encoding != "jpeg" && encoding != "png")
    throw std::invalid_argument("unknown image encoding '" + encoding + "'");
  cv::Mat src = mat;
  if (mat.type() == CV_32FC1) {
    if (encoding == "jpeg")
      throw std::invalid_argument("a depth image cannot be sent as jpeg (lossy); use png");
    src = metres_to_mm(mat);
    out.depth_scale(0.001);
  } else if (mat.type() == CV_16UC1 && encoding == "jpeg") {
    throw std::invalid_argument("a 16-bit image cannot be sent as jpeg; use png");
  }
  std::vector<int> params;
  if (encoding == "jpeg")
    params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  else
    params = {cv::IMWRITE_PNG_COMPRESSION, 1};  // fast: ~2x smaller depth, few ms
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(encoding == "jpeg" ? ".jpg" : ".png", src, buf, params))
    throw std::invalid_argument("cv::imencode failed for " + encoding);
  out.encoding(encoding);
  out.step(0);
  out.data() = std::move(buf);
}

cv::Mat decode_image(const msgs::Image& in, bool float_depth) {
  if (in.encoding().empty() || in.data().empty()) return {};
  cv::Mat m;
  if (in.encoding() == "jpeg" || in.encoding() == "png") {
    m = cv::imdecode(in.data(), cv::IMREAD_UNCHANGED);
    if (m.empty()) throw std::invalid_argument("cannot decode " + in.encoding() + " image");
  } else {
    const int type = raw_type(in.encoding());
    if (type < 0) throw std::invalid_argument("unknown image encoding '" + in.encoding() + "'");
    const std::size_t row = static_cast<std::size_t>(in.width()) * CV_ELEM_SIZE(type);
    if (in.data().size() != row * in.height())
      throw std::invalid_argument("image data has " + std::to_string(in.data().size()) + " bytes, expected " +
                                  std::to_string(row * in.height()));
    m = cv::Mat(static_cast<int>(in.height()), static_cast<int>(in.width()), type);
    std::memcpy(m.data, in.data().data(), in.data().size());
  }
  if (float_depth && in.depth_scale() > 0 && m.type() == CV_16UC1) {
    cv::Mat f;
    m.convertTo(f, CV_32FC1, in.depth_scale());
    return f;
  }
  return m;
}

}  // namespace rgbdflow::dds
