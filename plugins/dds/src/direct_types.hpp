// Direct (zero-copy) topic types for the large image types (internal).
//
// DirectRgbdImagePubSubType and DirectImagePubSubType register under the IDL names
// "rgbdflow::msgs::RgbdImage" / "rgbdflow::msgs::Image" and write exactly the standard
// CDR (XCDR1, DDS_CDR encapsulation) that the fastddsgen types of schemas/msgs/Image.idl
// write, so any subscriber built from the IDL reads them (tests/integration/dds/dds_wire_test
// compares the bytes). The difference is where the pixels live: a sample keeps every
// member except the two `data` sequences in the generated struct and holds the pixel
// bytes in an ImageBytes beside it (a cv::Mat sharing the frame's buffer). serialize()
// writes those bytes straight from the cv::Mat into the DataWriter's payload and
// deserialize() reads them straight into a new cv::Mat: one copy fewer on each side
// than filling / reading the generated sample, and no per-frame allocation of it.
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "image_codec.hpp"
#include "rgbdflow_msgs/Image.h"

namespace rgbdflow::dds {

/// Sample of DirectImagePubSubType: `meta.data()` stays empty, the bytes are in `data`.
struct DirectImage {
  msgs::Image meta;
  ImageBytes data;
};

/// Sample of DirectRgbdImagePubSubType: `meta.color().data()` and `meta.depth().data()`
/// stay empty, the bytes are in `color` / `depth`.
struct DirectRgbdImage {
  msgs::RgbdImage meta;
  ImageBytes color;
  ImageBytes depth;
};

/// Exact CDR size of the sample without encapsulation (what the generated
/// getCdrSerializedSize returns for the equivalent IDL sample).
std::size_t cdr_size(const DirectImage& s);
std::size_t cdr_size(const DirectRgbdImage& s);

class DirectImagePubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  DirectImagePubSubType();
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override { return new DirectImage(); }
  void deleteData(void* data) override { delete static_cast<DirectImage*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

class DirectRgbdImagePubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  DirectRgbdImagePubSubType();
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override { return new DirectRgbdImage(); }
  void deleteData(void* data) override { delete static_cast<DirectRgbdImage*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

}  // namespace rgbdflow::dds
