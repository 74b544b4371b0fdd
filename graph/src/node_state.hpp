// A node at run time (internal header): its instances, its edges, the steps it has
// formed and not yet released (in formation order), its scheduling state and metrics.
// Guarded by the executor's lock.
#pragma once

#include <functional>
#include <memory>

#include "edge.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow::detail {

/// What a source emitted recently, for the lag of the edges below it: the stamp of
/// each recent seq, and the source's stamp clock mapped onto the steady clock at its
/// earliest emission relative to its stamps (min over emissions of emission - stamp).
/// A source paced at its data rate emits frame k at its due time, so "now - (stamp_k +
/// offset)" is the lag behind real time, including the source's own lateness.
struct EmitRing {
  static std::int64_t steady_ns(Clock::time_point t) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  }
  static constexpr std::size_t kSize = 1024;                  // ~34 s at 30 Hz
  std::vector<std::pair<std::uint64_t, std::int64_t>> slots;  // seq, stamp_ns
  std::int64_t offset_ns = std::numeric_limits<std::int64_t>::max();
  void put(const Header& h, Clock::time_point now) {
    if (slots.empty()) slots.assign(kSize, {std::numeric_limits<std::uint64_t>::max(), 0});
    slots[h.seq % kSize] = {h.seq, h.stamp_ns};
    offset_ns = std::min(offset_ns, steady_ns(now) - h.stamp_ns);
  }
  /// The lag [ns] of a message with this source's frame `h` (seq and stamp) consumed
  /// at `now`; -1 when it is not one (another stamp: e.g. an end-of-stream result) or
  /// the seq left the ring.
  [[nodiscard]] std::int64_t lag_ns(const Header& h, Clock::time_point now) const {
    if (slots.empty()) return -1;
    const auto& s = slots[h.seq % kSize];
    if (s.first != h.seq || s.second != h.stamp_ns) return -1;
    return std::max<std::int64_t>(0, steady_ns(now) - (s.second + offset_ns));
  }
};

struct PendingStep {
  bool done = false;
  bool finish = false;  // a source said it has no more data
  Header header;        // the step header: progress bound for the outputs
  std::vector<std::pair<int, Packet>> outputs;
  std::vector<std::pair<int, Header>> releases;  // Context::release() on Emits::kLater ports
  std::vector<std::int64_t> complete_upto;       // per input port, when formed (Context::input_complete_upto)
};

struct NodeRt {
  const NodeDef* def = nullptr;
  const NodeType* type = nullptr;
  const NodeSpec* spec = nullptr;
  std::vector<std::unique_ptr<Node>> instances;
  std::vector<int> free_instances;
  std::vector<EdgeRt*> in_edges;                                      // per input port; nullptr = unconnected
  std::vector<std::vector<EdgeRt*>> out_edges;                        // per output port
  std::vector<detail::InputView> views;                               // per input port
  std::vector<std::vector<std::function<void(const Packet&)>>> taps;  // per output port
  bool source = false;
  FrameId frame;          // the node name, for headers of source steps
  int single_input = -1;  // index of the only connected input, -1 otherwise
  bool queued = false;
  bool source_finished = false;
  bool inputs_exhausted = false;
  bool waiting = false;  // alignment waits for a partner: nothing to do until an input changes
  /// The graph stalled with this node waiting: its next step may go without optional
  /// partners in front of a full required queue (see relax_stalled_join).
  bool lenient = false;
  bool failed = false;
  bool flushing = false;
  bool flushed = false;
  int in_flight = 0;
  std::deque<PendingStep*> pending;                     // in formation order; front is released next
  std::vector<std::unique_ptr<PendingStep>> step_pool;  // reused: keeps output capacity

  PendingStep* new_step() {
    if (step_pool.empty()) return new PendingStep();
    PendingStep* s = step_pool.back().release();
    step_pool.pop_back();
    return s;
  }
  void recycle(PendingStep* s) {
    s->outputs.clear();
    s->releases.clear();
    s->done = false;
    s->finish = false;
    step_pool.emplace_back(s);
  }
  ~NodeRt() {
    for (PendingStep* s : pending) delete s;
  }
  std::uint64_t source_seq = 0;
  EmitRing emitted;  // sources: when each recent seq left
  std::int64_t total = -1;
  /// Moving average of the processing time of a step [ns]; starts high, so a node
  /// runs one step at a time until it has proved cheap (see run_node).
  std::int64_t step_ns_avg = std::numeric_limits<std::int32_t>::max();
  bool step_measured = false;
  bool lossy_output = false;           // an output edge drops when full: run one step at a time
  std::int64_t queued_cost_ns = 0;     // what it added to the ready queue's cost
  NodeMetrics m;                       // its counters; snapshot_locked() adds the rest
  std::uint64_t productive_steps = 0;  // steps that emitted something
  detail::DurationHistogram proc;
};

}  // namespace rgbdflow::detail
