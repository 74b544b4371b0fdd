// Telemetry conversion and the monitor's line and table formats.
#include "telemetry.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "fields.hpp"

namespace rgbdflow::dds {

namespace {

// The run's figures by the Telemetry.idl member names; the node, edge and topic tables
// serve both the runtime's metrics (publisher) and the monitor's records (subscriber).
constexpr auto kNode =
    fields(DDS_SAME(name), DDS_SAME(type), DDS_SAME(state), DDS_SAME(rate_hz), DDS_SAME(steps),
           DDS_SAME(messages_in), DDS_SAME(messages_out), DDS_SAME(warnings), DDS_SAME(busy_s));
constexpr auto kEdge =
    fields(DDS_SAME(from), DDS_SAME(to), DDS_SAME(depth), DDS_SAME(capacity), DDS_SAME(high_water),
           DDS_SAME(delivered), DDS_SAME(dropped_full), DDS_SAME(dropped_unmatched), DDS_SAME(latency_p50_ms),
           DDS_SAME(latency_p99_ms), DDS_SAME(lag_ms), DDS_SAME(lag_p99_ms));
constexpr auto kTopic = fields(DDS_SAME(topic), DDS_SAME(published), DDS_SAME(dropped_queue_full));
constexpr auto kRun = fields(DDS_SAME(graph), DDS_SAME(elapsed_s), DDS_SAME(source_done),
                             DDS_SAME(source_total), DDS_SAME(lag_ms), DDS_SAME(nodes), DDS_SAME(edges));
constexpr auto kIdentity = fields(DDS_SAME(graph_file), DDS_SAME(host), DDS_SAME(pid));

}  // namespace

DDS_TABLE(NodeMetrics, msgs::NodeTelemetry, kNode, DDS_FIELD(proc_p50_ms, latency_p50_ms),
          DDS_FIELD(proc_p99_ms, latency_p99_ms));
DDS_TABLE(TelemetryNode, msgs::NodeTelemetry, kNode, DDS_SAME(latency_p50_ms), DDS_SAME(latency_p99_ms));
DDS_TABLE(EdgeMetrics, msgs::EdgeTelemetry, kEdge);
DDS_TABLE(TelemetryEdge, msgs::EdgeTelemetry, kEdge);
DDS_TABLE(TopicStats, msgs::TopicTelemetry, kTopic, DDS_FIELD(idl_type, type),
          DDS_OUT(subscribers, static_cast<std::uint32_t>(std::max(p.subscribers, 0))));
DDS_TABLE(TelemetryTopic, msgs::TopicTelemetry, kTopic, DDS_SAME(type), DDS_SAME(subscribers));
DDS_TABLE(TelemetryRecord, msgs::Telemetry, kRun, kIdentity, DDS_SAME(topics), DDS_FIELD(seq, header().seq),
          DDS_FIELD(end_of_stream, header().end_of_stream));

namespace {

std::string num(double v, int decimals = 2) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// A value safe for the key=value line format (no spaces).
std::string word(const std::string& s) {
  if (s.empty()) return "-";
  std::string out = s;
  std::replace(out.begin(), out.end(), ' ', '_');
  return out;
}

}  // namespace

void to_telemetry(const MetricsSnapshot& snapshot, const std::vector<TopicStats>& topics,
                  const TelemetryIdentity& id, msgs::Telemetry& out) {
  kRun.to(snapshot, out);
  kIdentity.to(id, out);
  convert(topics, out.topics());
}

TelemetryRecord to_record(const msgs::Telemetry& in) {
  TelemetryRecord r;
  convert(in, r);
  return r;
}

std::string TelemetryRecord::key() const { return graph + "@" + host + ":" + std::to_string(pid); }

std::vector<std::string> format_lines(const TelemetryRecord& r) {
  const std::string id = "graph=" + word(r.graph) + " host=" + word(r.host) +
                         " pid=" + std::to_string(r.pid) + " elapsed_s=" + num(r.elapsed_s, 1);
  std::vector<std::string> lines;
  if (r.end_of_stream) lines.push_back("end " + id);
  for (const auto& n : r.nodes) {
    lines.push_back("node " + id + " name=" + word(n.name) + " type=" + word(n.type) +
                    " state=" + word(n.state) + " rate_hz=" + num(n.rate_hz) +
                    " p50_ms=" + num(n.latency_p50_ms, 3) + " p99_ms=" + num(n.latency_p99_ms, 3) +
                    " steps=" + std::to_string(n.steps) + " in=" + std::to_string(n.messages_in) +
                    " out=" + std::to_string(n.messages_out) + " warnings=" + std::to_string(n.warnings));
  }
  for (const auto& e : r.edges) {
    lines.push_back("edge " + id + " from=" + word(e.from) + " to=" + word(e.to) +
                    " depth=" + std::to_string(e.depth) + " capacity=" + std::to_string(e.capacity) +
                    " delivered=" + std::to_string(e.delivered) +
                    " drops_full=" + std::to_string(e.dropped_full) +
                    " drops_unmatched=" + std::to_string(e.dropped_unmatched) +
                    " p50_ms=" + num(e.latency_p50_ms, 3) + " p99_ms=" + num(e.latency_p99_ms, 3) +
                    " lag_ms=" + num(e.lag_ms, 1) + " lag_p99_ms=" + num(e.lag_p99_ms, 1));
  }
  for (const auto& t : r.topics) {
    lines.push_back("topic " + id + " topic=" + word(t.topic) + " type=" + word(t.type) + " published=" +
                    std::to_string(t.published) + " dropped=" + std::to_string(t.dropped_queue_full) +
                    " subscribers=" + std::to_string(t.subscribers));
  }
  return lines;
}

std::string format_table(const std::vector<TelemetryRecord>& records) {
  std::ostringstream os;
  char buf[256];
  if (records.empty()) os << "waiting for telemetry on the domain...\n";
  for (const auto& r : records) {
    os << "graph " << r.graph << "  (" << r.host << ":" << r.pid << ")  elapsed " << num(r.elapsed_s, 1)
       << " s";
    if (r.source_total >= 0) os << "  progress " << r.source_done << "/" << r.source_total;
    os << "  lag " << num(r.lag_ms, 1) << " ms";
    if (r.end_of_stream) os << "  [stopped]";
    os << "\n";
    std::snprintf(buf, sizeof buf, "  %-18s %-16s %-9s %9s %9s %9s %9s %9s %6s\n", "node", "type", "state",
                  "rate/s", "p50 ms", "p99 ms", "in", "out", "warn");
    os << buf;
    for (const auto& n : r.nodes) {
      std::snprintf(buf, sizeof buf, "  %-18.18s %-16.16s %-9.9s %9.1f %9.2f %9.2f %9llu %9llu %6llu\n",
                    n.name.c_str(), n.type.c_str(), n.state.c_str(), n.rate_hz, n.latency_p50_ms,
                    n.latency_p99_ms, static_cast<unsigned long long>(n.messages_in),
                    static_cast<unsigned long long>(n.messages_out),
                    static_cast<unsigned long long>(n.warnings));
      os << buf;
    }
    if (!r.edges.empty()) {
      std::snprintf(buf, sizeof buf, "  %-37s %9s %9s %9s %9s %9s\n", "edge", "depth", "drops", "unmatched",
                    "p50 ms", "p99 ms");
      os << buf;
      for (const auto& e : r.edges) {
        const std::string name = e.from + " -> " + e.to;
        const std::string depth = std::to_string(e.depth) + "/" + std::to_string(e.capacity);
        std::snprintf(buf, sizeof buf, "  %-37.37s %9s %9llu %9llu %9.2f %9.2f\n", name.c_str(),
                      depth.c_str(), static_cast<unsigned long long>(e.dropped_full),
                      static_cast<unsigned long long>(e.dropped_unmatched), e.latency_p50_ms,
                      e.latency_p99_ms);
        os << buf;
      }
    }
    if (!r.topics.empty()) {
      std::snprintf(buf, sizeof buf, "  %-37s %9s %9s %9s\n", "topic", "published", "dropped", "subs");
      os << buf;
      for (const auto& t : r.topics) {
        std::snprintf(buf, sizeof buf, "  %-37.37s %9llu %9llu %9u\n", t.topic.c_str(),
                      static_cast<unsigned long long>(t.published),
                      static_cast<unsigned long long>(t.dropped_queue_full), t.subscribers);
        os << buf;
      }
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace rgbdflow::dds
