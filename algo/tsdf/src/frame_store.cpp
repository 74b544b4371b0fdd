// FrameStore: fused frames kept compact for re-integration (see frame_store.hpp).
#include "rgbdflow/tsdf/frame_store.hpp"

#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/tsdf/depth_codec.hpp"

namespace rgbdflow::vdb {

namespace {

std::vector<std::uint8_t> encode(const cv::Mat& image, const char* ext, const std::vector<int>& params) {
  std::vector<std::uint8_t> out;
  if (!cv::imencode(ext, image, out, params))
    throw std::runtime_error(std::string("frame store: cannot encode ") + ext);
  return out;
}

std::vector<std::uint8_t> raw(const cv::Mat& image) {
  const cv::Mat c = image.isContinuous() ? image : image.clone();
  return {c.data, c.data + c.total() * c.elemSize()};
}

/// z [m] -> units of 0.2 mm, rounded half away from zero (std::lround of z / unit, without
/// its call: trunc(x + 0.5), one down where the addition rounded up past x + 0.5).
inline std::uint16_t to_store_units(float depth_m) {
  const double z = depth_m;
  if (!(z > 0 && z <= kStoreDepthMaxM)) return 0;  // NaN, missing, beyond the store
  const double x = z / kStoreDepthUnitM;
  auto r = static_cast<std::uint32_t>(x + 0.5);
  if (static_cast<double>(r) - x > 0.5) --r;
  return static_cast<std::uint16_t>(r);
}

/// The depth codec of a coded storage (kZstd, kJpegLs).
DepthCodec codec_of(DepthStorage s) {
  return s == DepthStorage::kJpegLs ? DepthCodec::kJpegLs : DepthCodec::kZstd;
}

cv::Mat decode(const std::vector<std::uint8_t>& bytes, bool encoded, cv::Size size, int type) {
  if (!encoded) return cv::Mat(size, type, const_cast<std::uint8_t*>(bytes.data())).clone();
  cv::Mat m = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (m.empty() || m.size() != size || m.type() != type)
    throw std::runtime_error("frame store: a stored image does not decode to its size and type");
  return m;
}

}  // namespace

bool FrameStore::add(std::uint64_t seq, const DepthObservation& obs) {
  if (refused_ > 0) {
    ++refused_;
    return false;
  }
  Frame f;
  f.seq = seq;
  f.depth_camera = obs.depth_camera;
  f.color_camera = obs.color_camera;
  f.T_color_depth = obs.T_color_depth;
  f.score = obs.score;
  // Depth in units of 0.2 mm; missing (0, NaN) and beyond kStoreDepthMaxM stay 0.
  cv::Mat d16(obs.depth.size(), CV_16UC1);
  for (int v = 0; v < obs.depth.rows; ++v) {
    const float* in = obs.depth.ptr<float>(v);
    std::uint16_t* out = d16.ptr<std::uint16_t>(v);
    for (int u = 0; u < obs.depth.cols; ++u) out[u] = to_store_units(in[u]);
  }
  f.depth_size = d16.size();
  switch (opt_.depth) {
    case DepthStorage::kZstd:
    case DepthStorage::kJpegLs:
      f.depth = encode_depth16(d16, codec_of(opt_.depth));
      break;
    case DepthStorage::kPng:
      // zlib level 1 with run-length matches only: on Kinect depth faster and smaller
      // than the default strategy.
      f.depth =
          encode(d16, ".png",
                 {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
      break;
    default:
      f.depth = raw(d16);
      break;
  }
  if (!obs.color.empty() && opt_.color != ColorStorage::kNone) {
    f.color_size = obs.color.size();
    switch (opt_.color) {
      case ColorStorage::kJpeg:
        f.color = encode(obs.color, ".jpg", {cv::IMWRITE_JPEG_QUALITY, opt_.jpeg_quality});
        break;
      case ColorStorage::kPng:
        f.color = encode(obs.color, ".png", {cv::IMWRITE_PNG_COMPRESSION, 1});
        break;
      default:
        f.color = raw(obs.color);
        break;
    }
  }
  const auto n = static_cast<std::int64_t>(f.depth.size() + f.color.size() + sizeof(Frame));
  if (overflow(n)) return false;
  frames_.push_back(std::move(f));
  return true;
}

bool FrameStore::charge(std::int64_t bytes) {
  if (refused_ > 0) {
    ++refused_;
    return false;
  }
  return !overflow(bytes);
}

bool FrameStore::overflow(std::int64_t n) {
  if (bytes_ + n <= opt_.budget_bytes) {
    bytes_ += n;
    return false;
  }
  // An incomplete store cannot give the whole map again: let everything go.
  bytes_at_overflow_ = bytes_;
  released_ = static_cast<std::int64_t>(frames_.size());
  refused_ = 1;
  frames_.clear();
  frames_.shrink_to_fit();
  bytes_ = 0;
  return true;
}

DepthObservation FrameStore::observation(std::size_t i, const Eigen::Isometry3d& T_world_camera) const {
  const Frame& f = frames_.at(i);
  DepthObservation obs;
  cv::Mat d16;
  switch (opt_.depth) {
    case DepthStorage::kZstd:
    case DepthStorage::kJpegLs:
      d16 = decode_depth16(f.depth, f.depth_size, codec_of(opt_.depth));
      break;
    default:
      d16 = decode(f.depth, opt_.depth == DepthStorage::kPng, f.depth_size, CV_16UC1);
      break;
  }
  d16.convertTo(obs.depth, CV_32FC1, kStoreDepthUnitM);
  obs.depth_camera = f.depth_camera;
  if (!f.color.empty()) {
    obs.color = decode(f.color, opt_.color != ColorStorage::kRaw, f.color_size, CV_8UC3);
    obs.color_camera = f.color_camera;
  }
  obs.T_color_depth = f.T_color_depth;
  obs.T_world_camera = T_world_camera;
  obs.score = f.score;
  return obs;
}

}  // namespace rgbdflow::vdb
