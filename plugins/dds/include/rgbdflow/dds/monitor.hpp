// Telemetry and topic echo for `rgbdflow monitor` (another process on the domain):
// plain records, subscribers with callbacks, and the table / line formats.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rgbdflow/dds/dds.hpp"

namespace rgbdflow::dds {

struct TelemetryNode {
  std::string name, type, state;
  double rate_hz = 0, latency_p50_ms = 0, latency_p99_ms = 0, busy_s = 0;
  std::uint64_t steps = 0, messages_in = 0, messages_out = 0, warnings = 0;
};
struct TelemetryEdge {
  std::string from, to;
  std::uint32_t depth = 0, capacity = 0, high_water = 0;
  std::uint64_t delivered = 0, dropped_full = 0, dropped_unmatched = 0;
  double latency_p50_ms = 0, latency_p99_ms = 0;
  double lag_ms = 0, lag_p99_ms = 0;  ///< source lag: last message, p99 over the run
};
struct TelemetryTopic {
  std::string topic, type;
  std::uint64_t published = 0, dropped_queue_full = 0;
  std::uint32_t subscribers = 0;
};
/// One rgbdflow::msgs::Telemetry sample as plain data.
struct TelemetryRecord {
  std::string graph, graph_file, host;
  int pid = 0;
  double elapsed_s = 0;
  std::uint64_t seq = 0;
  std::uint64_t source_done = 0;
  std::int64_t source_total = -1;
  double lag_ms = 0;           ///< graph lag (the largest edge lag)
  bool end_of_stream = false;  ///< the graph stopped (last telemetry sample)
  std::vector<TelemetryNode> nodes;
  std::vector<TelemetryEdge> edges;
  std::vector<TelemetryTopic> topics;
  /// Identity of the graph instance on the domain: "graph@host:pid".
  [[nodiscard]] std::string key() const;
};

/// Receives the telemetry of every graph on the domain. Callbacks run on a Fast DDS
/// thread, one at a time.
class TelemetrySubscriber {
 public:
  TelemetrySubscriber(const DdsOptions& options, std::function<void(const TelemetryRecord&)> on_record);
  ~TelemetrySubscriber();
  TelemetrySubscriber(const TelemetrySubscriber&) = delete;
  TelemetrySubscriber& operator=(const TelemetrySubscriber&) = delete;
  /// Telemetry writers (graphs) matched now.
  [[nodiscard]] int writers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Echoes any topic in readable form, one line per sample. The topic's type is
/// taken from DDS discovery of its writers (standard built-in topics), so no type
/// needs to be given; a type this build has no IDL for is reported once.
/// What an echo has found so far (for `monitor` to say why nothing is printed).
struct EchoStatus {
  std::string type;              ///< IDL type of the discovered writer, "" before discovery
  bool reliable = false;         ///< the writer's reliability ...
  bool transient_local = false;  ///< ... and durability (the reader mirrors both)
  int writers_discovered = 0;    ///< writers of the topic known to discovery now
  int matched = 0;               ///< writers matched by the echo's reader now
  bool ever_matched = false;     ///< matched at least one writer at some point
  bool end_of_stream = false;    ///< an end-of-stream marker arrived
};

class TopicEcho {
 public:
  TopicEcho(const DdsOptions& options, std::string topic,
            std::function<void(const std::string& line)> on_line);
  ~TopicEcho();
  TopicEcho(const TopicEcho&) = delete;
  TopicEcho& operator=(const TopicEcho&) = delete;
  /// IDL type name once a writer was discovered, "" before.
  [[nodiscard]] std::string type_name() const;
  [[nodiscard]] EchoStatus status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Piped format: one line per node and per edge of a record, stable key=value fields:
///   node graph=G host=H pid=P name=N type=T state=S rate_hz=R p50_ms=A p99_ms=B steps=K in=I out=O
///   warnings=W edge graph=G ... from=F to=T depth=D capacity=C drops_full=X drops_unmatched=Y p50_ms=A
///   p99_ms=B topic graph=G ... topic=T published=P dropped=D subscribers=S
std::vector<std::string> format_lines(const TelemetryRecord& record);
/// Terminal table of several graphs (latest record of each), no ANSI codes.
std::string format_table(const std::vector<TelemetryRecord>& records);

}  // namespace rgbdflow::dds
