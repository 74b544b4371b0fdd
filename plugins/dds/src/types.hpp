// The topic type table (internal): IDL types by name and converters from rgbdflow
// payload types to IDL types (and back, where a subscriber can rebuild the payload).
//
// Adding a payload type is two declarations in converters.cpp: its field table
//   template <> inline constexpr auto kFields<MyPayload, msgs::MyIdl> =
//       fields(DDS_SAME(stamp_s), DDS_FIELD(points, xyz), ...);   // fields.hpp
// and its registration
//   add<MyPayload>(t, idl<msgs::MyIdl, msgs::MyIdlPubSubType>(t, kLarge, echo_my_idl), kSubscribable);
// (echo_my_idl: one readable line for `rgbdflow monitor --topic`).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "rgbdflow/graph/message.hpp"
#include "rgbdflow_msgs/Common.h"

namespace rgbdflow::dds {

/// Publish options that shape the conversion (from the `publish:` entry).
struct ConvertOptions {
  std::string encoding = "raw";  ///< images: raw | jpeg | png
  std::string depth_encoding;    ///< depth of RgbdFrame: 32FC1 | 16UC1 | png ("" = by encoding)
  int jpeg_quality = 90;         ///< [0, 100]
};

struct IdlType {
  std::string name;    ///< e.g. "rgbdflow::msgs::Pose"
  bool large = false;  ///< images, clouds, meshes, maps: best_effort + async by default
  std::function<eprosima::fastdds::dds::TopicDataType*()> make_pubsub;
  std::function<std::shared_ptr<void>()> create;
  std::function<msgs::MessageHeader&(void*)> header;
  std::function<std::string(const void*)> echo;  ///< one readable line
};

/// Zero-copy alternative of an IDL type (direct_types.hpp): the same type name and the
/// same CDR on the wire, but a sample that shares the payload's buffers. Used by the
/// writer threads and by PacketReader; other code (echo, raw peers) keeps the IDL type.
struct DirectType {
  std::function<eprosima::fastdds::dds::TopicDataType*()> make_pubsub;
  std::function<std::shared_ptr<void>()> create;  ///< empty sample (end-of-stream marker)
  std::function<msgs::MessageHeader&(void*)> header;
  /// Packet -> a new sample referring to the payload's pixels; header filled by the caller.
  std::function<std::shared_ptr<void>(const Packet&, const ConvertOptions&)> to_sample;
  /// Sample just taken -> packet with the original header (the pixels move out).
  std::function<Packet(void*)> from_sample;
};

struct Converter {
  std::string payload;  ///< rgbdflow payload type name
  const IdlType* idl = nullptr;
  std::vector<std::string> encodings;  ///< accepted `encoding` values (empty: option not accepted)
  /// Packet (of `payload`) -> a new IDL sample; header filled by the caller. The writer
  /// thread calls it for the types without `direct` (a new sample per packet).
  std::function<std::shared_ptr<void>(const Packet&, const ConvertOptions&)> to_idl;
  /// IDL sample -> packet with the original header; empty when not subscribable.
  std::function<Packet(const void*)> from_idl;
  /// Set for the large image types (RgbdFrame, Image): preferred by writers and readers.
  std::shared_ptr<const DirectType> direct;
};

class TypeTable {
 public:
  static const TypeTable& instance();
  [[nodiscard]] const IdlType* find_idl(std::string_view name) const;
  [[nodiscard]] const Converter* find_payload(std::string_view payload) const;
  [[nodiscard]] std::vector<std::string> payloads(bool subscribable_only) const;
  [[nodiscard]] std::vector<std::string> idl_names() const;

  // Registration (converters.cpp). add_idl keeps the first type of a name.
  const IdlType& add_idl(IdlType t) {
    std::string name = t.name;
    return idl_.try_emplace(std::move(name), std::move(t)).first->second;
  }
  void add_converter(Converter c) { converters_[c.payload] = std::move(c); }
  void set_direct(const std::string& payload, DirectType d) {
    converters_.at(payload).direct = std::make_shared<const DirectType>(std::move(d));
  }

 private:
  TypeTable();
  std::map<std::string, IdlType, std::less<>> idl_;
  std::map<std::string, Converter, std::less<>> converters_;
};

Header to_header(const msgs::MessageHeader& h);
void fill_header(const Header& in, msgs::MessageHeader& out);

/// "seq=.. stamp=..s frame=.." prefix of every echoed line.
std::string echo_header(const msgs::MessageHeader& h);

}  // namespace rgbdflow::dds
