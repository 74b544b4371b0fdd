// Messages: immutable, shared payloads with a header (sequence number, timestamp,
// frame id). A payload fans out to any number of consumers without a copy.
#pragma once

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>

namespace rgbdflow {

/// An interned frame / source name: copying it copies a pointer, which keeps the
/// header of every message cheap. Converts to and from std::string.
class FrameId {
 public:
  FrameId() = default;
  FrameId(std::string_view name);  // NOLINT(google-explicit-constructor)
  FrameId(const std::string& name) : FrameId(std::string_view(name)) {}  // NOLINT
  FrameId(const char* name) : FrameId(std::string_view(name)) {}         // NOLINT

  [[nodiscard]] const std::string& str() const { return name_ ? *name_ : empty_name(); }
  operator const std::string&() const { return str(); }  // NOLINT(google-explicit-constructor)
  [[nodiscard]] bool empty() const { return name_ == nullptr; }
  [[nodiscard]] const char* c_str() const { return str().c_str(); }

  friend bool operator==(const FrameId& a, const FrameId& b) { return a.name_ == b.name_; }
  friend bool operator==(const FrameId& a, std::string_view b) { return a.str() == b; }
  friend bool operator==(const FrameId& a, const char* b) { return a.str() == b; }
  friend bool operator==(const FrameId& a, const std::string& b) { return a.str() == b; }
  friend std::ostream& operator<<(std::ostream& os, const FrameId& f) { return os << f.str(); }

 private:
  static const std::string& empty_name();
  const std::string* name_ = nullptr;  // interned, never freed; nullptr = ""
};

/// Stable, human-readable name of a payload type: used in YAML errors, `inspect`, DDS.
/// Specialise with RGBDFLOW_PAYLOAD(Type, "Name") right after the type's definition.
template <class T>
struct PayloadName;

struct Header {
  std::uint64_t seq = 0;      ///< sequence number assigned by the source, strictly increasing
  std::int64_t stamp_ns = 0;  ///< acquisition time [ns], sensor or dataset clock
  FrameId frame_id;           ///< coordinate frame / source id, e.g. "camera"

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
#define RGBDFLOW_PAYLOAD(Type, NameLiteral)                \
  template <>                                              \
  struct rgbdflow::PayloadName<Type> {                     \
    static constexpr std::string_view value = NameLiteral; \
  }

// Built-in scalar payloads, handy for tests, counters and benchmarks.
RGBDFLOW_PAYLOAD(std::int64_t, "Int");
RGBDFLOW_PAYLOAD(double, "Double");
RGBDFLOW_PAYLOAD(std::string, "String");
