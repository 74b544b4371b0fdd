// Run metrics per node and per edge: counts, drops by reason, processing time
// percentiles, queue high-water marks. Snapshots are plain values (the CLI's
// summary table: rgbdflow/summary.hpp, tools/summary).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rgbdflow {

enum class NodeState { kIdle, kRunning, kFinished, kFailed };
inline const char* node_state_name(NodeState s) {
  static constexpr const char* kNames[] = {"idle", "running", "finished", "failed"};  // in enum order
  return kNames[static_cast<int>(s)];
}

struct NodeMetrics {
  std::string name;
  std::string type;
  std::uint64_t steps = 0;  ///< process() calls
  std::uint64_t messages_in = 0;
  std::uint64_t messages_out = 0;
  std::uint64_t warnings = 0;
  double proc_p50_ms = 0;
  double proc_p99_ms = 0;
  double busy_s = 0;   ///< total time inside process()
  double rate_hz = 0;  ///< steps per second over the last interval
  NodeState state = NodeState::kIdle;
};

struct EdgeMetrics {
  std::string from;  ///< "node.port"
  std::string to;    ///< "node.port"
  std::uint64_t delivered = 0;
  std::uint64_t dropped_full = 0;       ///< drop_oldest / latest evictions
  std::uint64_t dropped_unmatched = 0;  ///< released by the join: no partner
  std::size_t depth = 0;
  std::size_t capacity = 0;
  std::size_t high_water = 0;  ///< never above capacity
  /// Steps of the consumer that went without this optional partner because a required
  /// queue of the consumer was full (the partner lagged more than that queue holds).
  std::uint64_t late = 0;
  /// Most messages a producer's burst held back behind a full lossless queue (the
  /// producer waits until they have moved into the queue).
  std::size_t backlog_high_water = 0;
  double latency_p50_ms = 0;  ///< emission -> consumption
  double latency_p99_ms = 0;
  /// Source lag: from the time of source frame k (its stamp on the source's emission
  /// clock) to the consumption of a message with frame k's seq and stamp on this edge
  /// (queues and processing of every node on the way; docs/architecture.md "Metrics").
  double lag_ms = 0;  ///< of the last message consumed; 0 before the first
  double lag_p50_ms = 0;
  double lag_p99_ms = 0;
};

struct MetricsSnapshot {
  std::string graph;
  double elapsed_s = 0;
  std::vector<NodeMetrics> nodes;
  std::vector<EdgeMetrics> edges;
  std::uint64_t source_done = 0;   ///< messages emitted by sources so far
  std::int64_t source_total = -1;  ///< known total (e.g. dataset length), -1 if unknown
  double lag_ms = 0;               ///< graph lag: the largest EdgeMetrics::lag_ms
};

}  // namespace rgbdflow
