// Metrics: names and the end-of-run summary table.
#include "rgbdflow/graph/metrics.hpp"

#include <fmt/format.h>

namespace rgbdflow {

const char* node_state_name(NodeState s) {
  switch (s) {
    case NodeState::kIdle:
      return "idle";
    case NodeState::kRunning:
      return "running";
    case NodeState::kFinished:
      return "finished";
    case NodeState::kFailed:
      return "FAILED";
  }
  return "?";
}

std::string MetricsSnapshot::table() const {
  std::string out = fmt::format("graph '{}' ran {:.2f} s\n", graph, elapsed_s);
  out += fmt::format("{:<20} {:<16} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9} {:>6} {:<8}\n", "node", "type",
                     "steps", "in", "out", "rate/s", "p50 ms", "p99 ms", "warn", "state");
  for (const auto& n : nodes) {
    out += fmt::format("{:<20} {:<16} {:>8} {:>8} {:>8} {:>9.1f} {:>9.3f} {:>9.3f} {:>6} {:<8}\n", n.name,
                       n.type, n.steps, n.messages_in, n.messages_out, n.rate_hz, n.proc_p50_ms,
                       n.proc_p99_ms, n.warnings, node_state_name(n.state));
  }
  if (!edges.empty()) {
    out += fmt::format("{:<34} {:>9} {:>8} {:>9} {:>7} {:>10} {:>10} {:>10} {:>10}\n", "edge", "delivered",
                       "dropped", "unmatched", "hiwater", "lat p50 ms", "lat p99 ms", "lag p50 ms",
                       "lag p99 ms");
    for (const auto& e : edges) {
      out +=
          fmt::format("{:<34} {:>9} {:>8} {:>9} {:>3}/{:<3} {:>10.3f} {:>10.3f} {:>10.3f} {:>10.3f}\n",
                      e.from + " -> " + e.to, e.delivered, e.dropped_full, e.dropped_unmatched, e.high_water,
                      e.capacity, e.latency_p50_ms, e.latency_p99_ms, e.lag_p50_ms, e.lag_p99_ms);
    }
    for (const auto& e : edges) {
      if (e.late > 0)
        out += fmt::format(
            "{} -> {}: {} steps went without this optional input (it lagged more than the "
            "consumer's full queue holds)\n",
            e.from, e.to, e.late);
      if (e.backlog_high_water > 0)
        out += fmt::format("{} -> {}: a burst of up to {} messages waited behind the full queue\n", e.from,
                           e.to, e.backlog_high_water);
    }
  }
  return out;
}

}  // namespace rgbdflow
