// Direct serializers: the member order and encodings mirror the fastddsgen code for
// schemas/msgs/Image.idl (Image: header, name, width, height, encoding, step,
// depth_scale, camera, data; RgbdImage: header, color, depth, T_color_depth, stamp_s,
// has_ground_truth, T_world_camera_gt, source, index). `data` is the last member of
// Image, so everything before it can use the generated per-member code unchanged.
#include "direct_types.hpp"

#include <stdexcept>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include "rgbdflow_msgs/ImagePubSubTypes.h"

namespace rgbdflow::dds {

namespace fcdr = eprosima::fastcdr;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

constexpr const char* kImageName = "rgbdflow::msgs::Image";
constexpr const char* kRgbdName = "rgbdflow::msgs::RgbdImage";

/// Size of `meta` (whose data is empty) plus `n` data bytes, starting at `cur`.
std::size_t image_size(const msgs::Image& meta, std::size_t n, std::size_t cur) {
  return msgs::Image::getCdrSerializedSize(meta, cur) + n;  // data: last member, octets (no padding)
}

void put_bytes(fcdr::Cdr& s, const ImageBytes& b) {
  s << static_cast<std::uint32_t>(b.size());
  if (!b.pixels.empty()) {
    if (b.pixels.isContinuous()) {
      s.serializeArray(b.pixels.data, b.size());
    } else {  // an ROI: its rows one after another, as the sequence holds them
      const std::size_t row = b.pixels.cols * b.pixels.elemSize();
      for (int r = 0; r < b.pixels.rows; ++r) s.serializeArray(b.pixels.ptr(r), row);
    }
  } else if (!b.bytes.empty()) {
    s.serializeArray(b.bytes.data(), b.bytes.size());
  }
}

void put_image(fcdr::Cdr& s, const msgs::Image& m, const ImageBytes& b) {
  s << m.header();
  s << m.name().c_str();
  s << m.width();
  s << m.height();
  s << m.encoding().c_str();
  s << m.step();
  s << m.depth_scale();
  s << m.camera();
  put_bytes(s, b);
}

/// Reads the data sequence: a raw encoding of the announced size goes straight into a
/// new cv::Mat, anything else into `bytes`. `end` is the payload size (bounds check
/// before any allocation).
void get_bytes(fcdr::Cdr& d, std::size_t end, const msgs::Image& m, ImageBytes& b) {
  std::uint32_t n = 0;
  d >> n;
  if (n > end - std::min(end, d.getSerializedDataLength()))
    throw fcdr::exception::NotEnoughMemoryException("image data longer than the payload");
  b.pixels.release();
  b.bytes.clear();
  if (n == 0) return;
  const int type = raw_pixel_type(m.encoding());
  if (type >= 0 && m.width() > 0 &&
      static_cast<std::size_t>(n) == static_cast<std::size_t>(m.width()) * CV_ELEM_SIZE(type) * m.height()) {
    b.pixels.create(static_cast<int>(m.height()), static_cast<int>(m.width()), type);
    d.deserializeArray(b.pixels.data, n);
  } else {
    b.bytes.resize(n);
    d.deserializeArray(b.bytes.data(), n);
  }
}

void get_image(fcdr::Cdr& d, std::size_t end, msgs::Image& m, ImageBytes& b) {
  d >> m.header();
  d >> m.name();
  d >> m.width();
  d >> m.height();
  d >> m.encoding();
  d >> m.step();
  d >> m.depth_scale();
  d >> m.camera();
  m.data().clear();
  get_bytes(d, end, m, b);
}

void put_rgbd(fcdr::Cdr& s, const DirectRgbdImage& x) {
  const msgs::RgbdImage& m = x.meta;
  s << m.header();
  put_image(s, m.color(), x.color);
  put_image(s, m.depth(), x.depth);
  s << m.T_color_depth();
  s << m.stamp_s();
  s << m.has_ground_truth();
  s << m.T_world_camera_gt();
  s << m.source().c_str();
  s << m.index();
}

void get_rgbd(fcdr::Cdr& d, std::size_t end, DirectRgbdImage& x) {
  msgs::RgbdImage& m = x.meta;
  d >> m.header();
  get_image(d, end, m.color(), x.color);
  get_image(d, end, m.depth(), x.depth);
  d >> m.T_color_depth();
  d >> m.stamp_s();
  d >> m.has_ground_truth();
  d >> m.T_world_camera_gt();
  d >> m.source();
  d >> m.index();
}

/// The generated types' framing: DDS_CDR encapsulation in the host byte order.
template <class Put>
bool serialize_with(SerializedPayload_t* payload, Put put) {
  fcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->max_size);
  fcdr::Cdr ser(buffer, fcdr::Cdr::DEFAULT_ENDIAN, fcdr::Cdr::DDS_CDR);
  payload->encapsulation = ser.endianness() == fcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
  try {
    ser.serialize_encapsulation();
    put(ser);
  } catch (const fcdr::exception::Exception&) {
    return false;
  }
  payload->length = static_cast<std::uint32_t>(ser.getSerializedDataLength());
  return true;
}

template <class Get>
bool deserialize_with(SerializedPayload_t* payload, Get get) {
  try {
    fcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->length);
    fcdr::Cdr deser(buffer, fcdr::Cdr::DEFAULT_ENDIAN, fcdr::Cdr::DDS_CDR);
    deser.read_encapsulation();
    payload->encapsulation = deser.endianness() == fcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
    get(deser, static_cast<std::size_t>(payload->length));
  } catch (const fcdr::exception::Exception&) {
    return false;
  } catch (const std::bad_alloc&) {
    return false;
  }
  return true;
}

}  // namespace

std::size_t cdr_size(const DirectImage& s) { return image_size(s.meta, s.data.size(), 0); }

std::size_t cdr_size(const DirectRgbdImage& s) {
  const msgs::RgbdImage& m = s.meta;
  std::size_t cur = 0;
  cur += msgs::MessageHeader::getCdrSerializedSize(m.header(), cur);
  cur += image_size(m.color(), s.color.size(), cur);
  cur += image_size(m.depth(), s.depth.size(), cur);
  cur += msgs::Transform3::getCdrSerializedSize(m.T_color_depth(), cur);
  cur += 8 + fcdr::Cdr::alignment(cur, 8);  // stamp_s
  cur += 1;                                 // has_ground_truth
  cur += msgs::Transform3::getCdrSerializedSize(m.T_world_camera_gt(), cur);
  cur += 4 + fcdr::Cdr::alignment(cur, 4) + m.source().size() + 1;
  cur += 8 + fcdr::Cdr::alignment(cur, 8);  // index
  return cur;
}

// ---- Image ----------------------------------------------------------------------------------

DirectImagePubSubType::DirectImagePubSubType() {
  setName(kImageName);
  m_typeSize = msgs::ImagePubSubType().m_typeSize;  // same initial payload reservation
  m_isGetKeyDefined = false;
}

bool DirectImagePubSubType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& x = *static_cast<const DirectImage*>(data);
  return serialize_with(payload, [&](fcdr::Cdr& s) { put_image(s, x.meta, x.data); });
}

bool DirectImagePubSubType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& x = *static_cast<DirectImage*>(data);
  return deserialize_with(payload, [&](fcdr::Cdr& d, std::size_t end) { get_image(d, end, x.meta, x.data); });
}

std::function<uint32_t()> DirectImagePubSubType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<uint32_t>(cdr_size(*static_cast<const DirectImage*>(data)) + 4u); };
}

// ---- RgbdImage ------------------------------------------------------------------------------

DirectRgbdImagePubSubType::DirectRgbdImagePubSubType() {
  setName(kRgbdName);
  m_typeSize = msgs::RgbdImagePubSubType().m_typeSize;
  m_isGetKeyDefined = false;
}

bool DirectRgbdImagePubSubType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& x = *static_cast<const DirectRgbdImage*>(data);
  return serialize_with(payload, [&](fcdr::Cdr& s) { put_rgbd(s, x); });
}

bool DirectRgbdImagePubSubType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& x = *static_cast<DirectRgbdImage*>(data);
  return deserialize_with(payload, [&](fcdr::Cdr& d, std::size_t end) { get_rgbd(d, end, x); });
}

std::function<uint32_t()> DirectRgbdImagePubSubType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<uint32_t>(cdr_size(*static_cast<const DirectRgbdImage*>(data)) + 4u); };
}

}  // namespace rgbdflow::dds
