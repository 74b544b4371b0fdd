// Telemetry conversion and the monitor's line and table formats.
#include "telemetry.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace rgbdflow::dds {

namespace {

const char* state_str(NodeState s) {
  switch (s) {
    case NodeState::kIdle:
      return "idle";
    case NodeState::kRunning:
      return "running";
    case NodeState::kFinished:
      return "finished";
    case NodeState::kFailed:
      return "failed";
  }
  return "unknown";
}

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
  out.graph(snapshot.graph);
  out.graph_file(id.graph_file);
  out.host(id.host);
  out.pid(id.pid);
  out.elapsed_s(snapshot.elapsed_s);
  out.source_done(snapshot.source_done);
  out.source_total(snapshot.source_total);
  out.lag_ms(snapshot.lag_ms);
  out.nodes().resize(snapshot.nodes.size());
  for (std::size_t i = 0; i < snapshot.nodes.size(); ++i) {
    const NodeMetrics& n = snapshot.nodes[i];
    msgs::NodeTelemetry& o = out.nodes()[i];
    o.name(n.name);
    o.type(n.type);
    o.state(state_str(n.state));
    o.rate_hz(n.rate_hz);
    o.latency_p50_ms(n.proc_p50_ms);
    o.latency_p99_ms(n.proc_p99_ms);
    o.steps(n.steps);
    o.messages_in(n.messages_in);
    o.messages_out(n.messages_out);
    o.warnings(n.warnings);
    o.busy_s(n.busy_s);
  }
  out.edges().resize(snapshot.edges.size());
  for (std::size_t i = 0; i < snapshot.edges.size(); ++i) {
    const EdgeMetrics& e = snapshot.edges[i];
    msgs::EdgeTelemetry& o = out.edges()[i];
    o.from(e.from);
    o.to(e.to);
    o.depth(static_cast<std::uint32_t>(e.depth));
    o.capacity(static_cast<std::uint32_t>(e.capacity));
    o.high_water(static_cast<std::uint32_t>(e.high_water));
    o.delivered(e.delivered);
    o.dropped_full(e.dropped_full);
    o.dropped_unmatched(e.dropped_unmatched);
    o.latency_p50_ms(e.latency_p50_ms);
    o.latency_p99_ms(e.latency_p99_ms);
    o.lag_ms(e.lag_ms);
    o.lag_p99_ms(e.lag_p99_ms);
  }
  out.topics().resize(topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    msgs::TopicTelemetry& o = out.topics()[i];
    o.topic(topics[i].topic);
    o.type(topics[i].idl_type);
    o.published(topics[i].published);
    o.dropped_queue_full(topics[i].dropped_queue_full);
    o.subscribers(static_cast<std::uint32_t>(std::max(topics[i].subscribers, 0)));
  }
}

TelemetryRecord to_record(const msgs::Telemetry& in) {
  TelemetryRecord r;
  r.graph = in.graph();
  r.graph_file = in.graph_file();
  r.host = in.host();
  r.pid = in.pid();
  r.elapsed_s = in.elapsed_s();
  r.seq = in.header().seq();
  r.source_done = in.source_done();
  r.source_total = in.source_total();
  r.lag_ms = in.lag_ms();
  r.end_of_stream = in.header().end_of_stream();
  for (const auto& n : in.nodes()) {
    r.nodes.push_back({n.name(), n.type(), n.state(), n.rate_hz(), n.latency_p50_ms(), n.latency_p99_ms(),
                       n.busy_s(), n.steps(), n.messages_in(), n.messages_out(), n.warnings()});
  }
  for (const auto& e : in.edges()) {
    r.edges.push_back({e.from(), e.to(), e.depth(), e.capacity(), e.high_water(), e.delivered(),
                       e.dropped_full(), e.dropped_unmatched(), e.latency_p50_ms(), e.latency_p99_ms(),
                       e.lag_ms(), e.lag_p99_ms()});
  }
  for (const auto& t : in.topics()) {
    r.topics.push_back({t.topic(), t.type(), t.published(), t.dropped_queue_full(), t.subscribers()});
  }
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
