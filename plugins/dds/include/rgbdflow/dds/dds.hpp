// The rgbdflow DDS layer as seen by its users (the `dds` extension, the
// `dds_subscribe` node, `rgbdflow monitor`, tests): transport options, topic-name
// rules, the topic type table, a packet reader. No Fast DDS type appears here.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rgbdflow/graph/message.hpp"

namespace rgbdflow::dds {

/// The telemetry topic every graph publishes (fixed schema rgbdflow::msgs::Telemetry).
inline constexpr std::string_view kTelemetryTopic = "rgbdflow/telemetry";

/// Domain and transport of one DomainParticipant. The same keys are accepted by the
/// `extensions: {dds: ...}` YAML section, the dds_subscribe params and the monitor.
struct DdsOptions {
  int domain = 0;  ///< DDS domain id [0, 232]; from_map: $RGBDFLOW_DDS_DOMAIN or 0
  /// loopback: UDPv4 on 127.0.0.1 (initial peer 127.0.0.1) + shared memory (default);
  /// shm: shared memory only; udp: UDPv4 on 127.0.0.1 only; default: Fast DDS
  /// built-ins (UDPv4 on every interface with multicast discovery + shared memory);
  /// profile: exactly what the XML profile says.
  std::string transport = "loopback";
  std::string profile;       ///< Fast DDS XML profile file ("" = none)
  std::string profile_name;  ///< participant profile in it ("" = its default profile)
  /// Intra-process delivery (process-wide Fast DDS setting, applied when set):
  /// "" leaves the library default (full), "off" forces every sample through a transport.
  std::string intraprocess;
  /// Names on the wire: "rgbdflow" (topic and IDL type names as they are) or "ros2"
  /// (the ROS 2 DDS mapping: topic "rt/<topic>", type "rgbdflow_msgs::msg::dds_::<T>_"
  /// for rgbdflow::msgs::<T>; same CDR), so that ROS 2 tools discover the topics.
  std::string naming = "rgbdflow";

  /// Parses domain/transport/profile/profile_name/intraprocess/naming from string options;
  /// other keys are ignored. Throws std::invalid_argument naming the bad key.
  static DdsOptions from_map(const std::map<std::string, std::string>& options);
};

/// $RGBDFLOW_DDS_DOMAIN when set to a valid id, else 0: the domain when none is given.
int default_domain();

/// "" when `topic` is a valid rgbdflow topic name, else what is wrong with it.
/// Rules: 1-200 characters of [A-Za-z0-9_/], starts with a letter, no "//", no
/// trailing '/', and not the reserved telemetry topic.
std::string check_topic_name(std::string_view topic, bool allow_reserved = false);

/// The topic name on the wire for `naming` ("rgbdflow": unchanged; "ros2": "rt/" + topic).
std::string wire_topic_name(const std::string& naming, const std::string& topic);
/// The type name on the wire for `naming` ("ros2": rgbdflow::msgs::Pose ->
/// rgbdflow_msgs::msg::dds_::Pose_).
std::string wire_type_name(const std::string& naming, const std::string& idl_name);
/// The IDL type name behind a wire type name of either naming ("" if neither).
std::string idl_name_of_wire_type(const std::string& wire_type);

/// Payload types that can be published (have a converter to an IDL type), sorted.
std::vector<std::string> publishable_payloads();
/// Payload types a subscriber can rebuild from their IDL type, sorted.
std::vector<std::string> subscribable_payloads();
/// IDL type name for a payload type ("PoseStamped" -> "rgbdflow::msgs::Pose"), "" if none.
std::string idl_type_of(std::string_view payload);
/// All IDL type names this build knows (for echo), sorted.
std::vector<std::string> idl_type_names();

/// Reader QoS and behaviour.
struct ReaderSettings {
  bool reliable = true;
  int depth = 16;                ///< KEEP_LAST history depth
  bool transient_local = false;  ///< also receive what a transient_local writer kept
};

/// Takes samples of one topic and converts them back to rgbdflow packets (original
/// header seq/stamp/frame_id). Fast DDS's own threads receive; take() is polled.
class PacketReader {
 public:
  /// Throws std::invalid_argument for an unknown payload type or a bad topic name,
  /// std::runtime_error when DDS entities cannot be created.
  PacketReader(const DdsOptions& options, const std::string& topic, const std::string& payload,
               const ReaderSettings& settings = {});
  ~PacketReader();
  PacketReader(const PacketReader&) = delete;
  PacketReader& operator=(const PacketReader&) = delete;

  /// The next packet, waiting at most `wait_s` for one; nullopt when none arrived.
  /// End-of-stream markers are consumed here and set end_of_stream().
  std::optional<Packet> take(double wait_s);
  [[nodiscard]] bool end_of_stream() const;  ///< a writer sent its EOS marker
  [[nodiscard]] int matched() const;         ///< writers currently matched
  [[nodiscard]] bool writer_lost() const;    ///< matched once, now zero writers
  /// Waits until at least `n` writers matched; false on timeout.
  bool wait_for_writers(int n, double timeout_s);
  [[nodiscard]] std::uint64_t received() const;
  /// CLOCK_REALTIME publish time of the last taken packet [ns] (latency measurement).
  [[nodiscard]] std::int64_t last_publish_ns() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// CLOCK_REALTIME now [ns]: comparable across processes on one host.
std::int64_t realtime_ns();

}  // namespace rgbdflow::dds
