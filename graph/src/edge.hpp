// An edge at run time (internal header): its bounded queue, the credits steps in
// flight have taken, the backlog of a lossless edge, the producer's progress bound
// and the edge's metrics. Every function here is called with the executor's lock held.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <vector>

#include "rgbdflow/graph/align.hpp"
#include "histogram.hpp"
#include "rgbdflow/graph/graph_def.hpp"
#include "rgbdflow/graph/metrics.hpp"

namespace rgbdflow::detail {

struct NodeRt;

struct EdgeRt {
  const EdgeDef* def = nullptr;
  NodeRt* from = nullptr;
  int from_port = -1;
  NodeRt* to = nullptr;
  int to_port = -1;
  std::size_t capacity = 4;
  QueuePolicy policy = QueuePolicy::kBlock;
  std::deque<QueuedPacket> queue;
  std::size_t reserved = 0;  // credits taken by steps in flight
  /// A lossless edge's overflow, in emission order: packets a step emitted beyond the
  /// queue's room, and the bound updates and end of stream that came after them. The
  /// consumer sees them only as they move into the queue (drain()).
  struct Backlogged {
    Packet packet;  // empty: a bound update (or the end of stream) only
    Clock::time_point enqueued;
    std::int64_t bound_seq = -1;
    std::int64_t bound_stamp_ns = std::numeric_limits<std::int64_t>::min();
    bool end = false;
  };
  std::deque<Backlogged> backlog;
  bool ended = false;
  std::int64_t bound_seq = -1;
  std::int64_t bound_stamp_ns = std::numeric_limits<std::int64_t>::min();
  EdgeMetrics m;  // its counters; snapshot_locked() adds depth, latency and lag
  detail::DurationHistogram latency;
  // Source lag (see EdgeMetrics::lag_ms): the sources upstream of this edge.
  std::vector<const NodeRt*> origins;
  detail::DurationHistogram lag;
  std::int64_t lag_last_ns = 0;
};

/// The consumer still takes messages (it has not failed, flushed or begun to flush).
bool consumer_alive(const EdgeRt& e);
/// Pushes one packet into the queue by the edge's policy. A lossless queue that is full
/// (a step emitted more than the credit it took) puts it in the backlog.
void deliver(EdgeRt& e, Packet p, Clock::time_point now);
/// Moves the producer's progress bound forward, behind its backlog if it has one.
void advance_bound(EdgeRt& e, std::int64_t seq, std::int64_t stamp);
/// The producer will emit nothing more: ends the edge, behind its backlog.
void end_edge(EdgeRt& e);
/// Moves what the queue has room for from the backlog into it, applying the bound
/// updates on the way. True when the consumer's view changed.
bool drain(EdgeRt& e);
/// Empties the queue and the backlog (the consumer will not run again).
void clear(EdgeRt& e);

// Credits: a step takes one slot of every lossless edge downstream when it is formed
// and gives it back when it is released, so no worker ever waits on a full queue.
/// Steps `n` may start now, limited by the lossless edges downstream.
std::size_t credits(const NodeRt& n);
/// A step of `n` was formed: takes a slot of every live lossless edge downstream.
void take_credits(NodeRt& n);
/// A step of `n` was released (or taken back) on `e`: returns its slot.
void return_credit(EdgeRt& e);
/// Source lag of a message with header `h` consumed at `now`: the largest among the
/// sources upstream (none when no source emitted that seq and stamp recently).
void record_lag(EdgeRt& e, const Header& h, Clock::time_point now);

}  // namespace rgbdflow::detail
