// Messages: immutable, shared payloads with a header (sequence number, timestamp,
// frame id). A payload fans out to any number of consumers without a copy.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

namespace rgbdflow {

/// Stable, human-readable name of a payload type: used in YAML errors, `inspect`, DDS.
/// Specialise with RGBDFLOW_PAYLOAD(Type, "Name") right after the type's definition.
template <class T>
struct PayloadName;

struct Header {
  std::uint64_t seq = 0;       ///< sequence number assigned by the source, strictly increasing
  std::int64_t stamp_ns = 0;   ///< acquisition time [ns], sensor or dataset clock
  std::string frame_id;        ///< coordinate frame / source id, e.g. "camera"

  [[nodiscard]] double stamp_s() const { return static_cast<double>(stamp_ns) * 1e-9; }
};

/// One message on an edge: header plus type-erased immutable payload.
class Packet {
 public:
  Packet() = default;
  Packet(Header header, std::string_view type, std::shared_ptr<const void> data)
      : header_(std::move(header)), type_(type), data_(std::move(data)) {}

  [[nodiscard]] const Header& header() const { return header_; }
  [[nodiscard]] std::string_view type() const { return type_; }
  [[nodiscard]] bool empty() const { return data_ == nullptr; }
  [[nodiscard]] const std::shared_ptr<const void>& data() const { return data_; }

  /// Typed view; nullptr when the payload is of another type.
  template <class T>
  [[nodiscard]] std::shared_ptr<const T> as() const {
    if (type_ != PayloadName<T>::value) return nullptr;
    return std::static_pointer_cast<const T>(data_);
  }

 private:
  Header header_;
  std::string_view type_;  // points at PayloadName<T>::value (static storage)
  std::shared_ptr<const void> data_;
};

template <class T>
Packet make_packet(Header header, std::shared_ptr<const T> value) {
  return Packet(std::move(header), PayloadName<T>::value, std::move(value));
}

}  // namespace rgbdflow

/// Declares the stable name of a payload type. Use at global namespace scope.
#define RGBDFLOW_PAYLOAD(Type, NameLiteral)                 \
  template <>                                               \
  struct rgbdflow::PayloadName<Type> {                      \
    static constexpr std::string_view value = NameLiteral;  \
  }

// Built-in scalar payloads, handy for tests, counters and benchmarks.
RGBDFLOW_PAYLOAD(std::int64_t, "Int");
RGBDFLOW_PAYLOAD(double, "Double");
RGBDFLOW_PAYLOAD(std::string, "String");
