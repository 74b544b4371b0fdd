// The end-of-run summary table (see rgbdflow/summary.hpp).
#include "rgbdflow/summary.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace rgbdflow {

// Fits 100 columns for node and type names up to 34 characters together and edges
// up to 46 ("node.port -> node.port"; latencies in ms): the name columns are as wide
// as their longest entry (never cut), the figures take 66 (nodes) and 54 (edges).
std::string summary_table(const MetricsSnapshot& m) {
  std::size_t name_w = 4, type_w = 4, edge_w = 4;
  for (const auto& n : m.nodes) {
    name_w = std::max(name_w, n.name.size());
    type_w = std::max(type_w, n.type.size());
  }
  const std::string edge_title = "edge (latency in ms)";
  edge_w = edge_title.size();
  for (const auto& e : m.edges) edge_w = std::max(edge_w, e.from.size() + 4 + e.to.size());
  std::string out = fmt::format("graph '{}' ran {:.2f} s\n", m.graph, m.elapsed_s);
  out += fmt::format("{:<{}} {:<{}} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>4} {:<8}\n", "node", name_w,
                     "type", type_w, "steps", "in", "out", "rate/s", "p50 ms", "p99 ms", "warn", "state");
  for (const auto& n : m.nodes) {
    out += fmt::format("{:<{}} {:<{}} {:>7} {:>7} {:>7} {:>8.1f} {:>8.3f} {:>8.3f} {:>4} {:<8}\n", n.name,
                       name_w, n.type, type_w, n.steps, n.messages_in, n.messages_out, n.rate_hz,
                       n.proc_p50_ms, n.proc_p99_ms, n.warnings, node_state_name(n.state));
  }
  if (!m.edges.empty()) {
    // Queue latency and source lag: p99 only, so that the table fits 100 columns (p50s
    // are in the snapshot, telemetry and `rgbdflow monitor`).
    out += fmt::format("{:<{}} {:>9} {:>7} {:>9} {:>7} {:>8} {:>8}\n", edge_title, edge_w, "delivered",
                       "dropped", "unmatched", "hiwater", "lat p99", "lag p99");
    for (const auto& e : m.edges) {
      out += fmt::format("{:<{}} {:>9} {:>7} {:>9} {:>3}/{:<3} {:>8.2f} {:>8.2f}\n", e.from + " -> " + e.to,
                         edge_w, e.delivered, e.dropped_full, e.dropped_unmatched, e.high_water, e.capacity,
                         e.latency_p99_ms, e.lag_p99_ms);
    }
    for (const auto& e : m.edges) {
      if (e.late > 0)
        out += fmt::format("{} -> {}: {} steps went without it (it lagged beyond a full queue)\n", e.from,
                           e.to, e.late);
      if (e.backlog_high_water > 0)
        out += fmt::format("{} -> {}: bursts of up to {} held behind the full queue\n", e.from, e.to,
                           e.backlog_high_water);
    }
  }
  return out;
}

}  // namespace rgbdflow
