// Edges and credits (see edge.hpp).
#include "edge.hpp"

#include <algorithm>

#include "node_state.hpp"

namespace rgbdflow::detail {

bool consumer_alive(const EdgeRt& e) { return !e.to->failed && !e.to->flushed && !e.to->flushing; }

void deliver(EdgeRt& e, Packet p, Clock::time_point now) {
  if (!consumer_alive(e)) return;
  switch (e.policy) {
    case QueuePolicy::kBlock:
      if (!e.backlog.empty() || e.queue.size() >= e.capacity) {
        e.backlog.push_back({std::move(p), now});
        e.m.backlog_high_water = std::max(e.m.backlog_high_water, e.backlog.size());
        ++e.m.delivered;
        return;
      }
      break;
    case QueuePolicy::kDropOldest:
      while (e.queue.size() >= e.capacity) {
        e.queue.pop_front();
        ++e.m.dropped_full;
      }
      break;
    case QueuePolicy::kLatest:
      e.m.dropped_full += e.queue.size();
      e.queue.clear();
      break;
  }
  e.queue.push_back({std::move(p), now});
  ++e.m.delivered;
  e.m.high_water = std::max(e.m.high_water, e.queue.size());
}

void advance_bound(EdgeRt& e, std::int64_t seq, std::int64_t stamp) {
  if (!e.backlog.empty()) {
    e.backlog.push_back({Packet{}, {}, seq, stamp, false});
    return;
  }
  e.bound_seq = std::max(e.bound_seq, seq);
  e.bound_stamp_ns = std::max(e.bound_stamp_ns, stamp);
}

void end_edge(EdgeRt& e) {
  if (e.backlog.empty()) {
    e.ended = true;
  } else {
    e.backlog.push_back({Packet{}, {}, -1, std::numeric_limits<std::int64_t>::min(), true});
  }
}

bool drain(EdgeRt& e) {
  bool changed = false;
  while (!e.backlog.empty()) {
    EdgeRt::Backlogged& b = e.backlog.front();
    if (!b.packet.empty()) {
      if (e.queue.size() >= e.capacity) break;
      e.queue.push_back({std::move(b.packet), b.enqueued});
      e.m.high_water = std::max(e.m.high_water, e.queue.size());
    } else if (b.end) {
      e.ended = true;
    } else {
      e.bound_seq = std::max(e.bound_seq, b.bound_seq);
      e.bound_stamp_ns = std::max(e.bound_stamp_ns, b.bound_stamp_ns);
    }
    e.backlog.pop_front();
    changed = true;
  }
  if (changed) e.to->waiting = false;
  return changed;
}

void clear(EdgeRt& e) {
  e.queue.clear();
  e.backlog.clear();
}

void record_lag(EdgeRt& e, const Header& h, Clock::time_point now) {
  std::int64_t lag = -1;
  for (const NodeRt* src : e.origins) lag = std::max(lag, src->emitted.lag_ns(h, now));
  if (lag < 0) return;
  e.lag_last_ns = lag;
  e.lag.add(lag);
}

std::size_t credits(const NodeRt& n) {
  std::size_t room = SIZE_MAX;
  for (const auto& port : n.out_edges)
    for (const EdgeRt* e : port) {
      if (e->policy != QueuePolicy::kBlock || !consumer_alive(*e)) continue;
      if (!e->backlog.empty()) return 0;  // its last burst has not drained yet
      const std::size_t used = e->queue.size() + e->reserved;
      room = std::min(room, used >= e->capacity ? 0 : e->capacity - used);
    }
  return room;
}

void take_credits(NodeRt& n) {
  for (auto& port : n.out_edges)
    for (EdgeRt* e : port)
      if (e->policy == QueuePolicy::kBlock && consumer_alive(*e)) ++e->reserved;
}

void return_credit(EdgeRt& e) {
  if (e.policy == QueuePolicy::kBlock && e.reserved > 0) --e.reserved;
}

}  // namespace rgbdflow::detail
