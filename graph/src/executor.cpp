// The scheduler. One mutex guards all queues and node states; workers hold it only
// to form steps and to release their outputs, never while node code runs. A node
// is started only when its inputs align and every lossless downstream queue has a
// free credit for each step, so no worker ever waits on a full queue and any DAG
// (diamonds, joins) progresses with any policy. Steps of one node wait in a queue
// and are released in the order they were formed, which keeps `parallel: N`
// outputs in sequence order. After each step the producer's progress bound (seq, stamp) moves
// forward on its output edges, so a skipped or gated message releases its partners; a port
// declared Emits::kLater moves its bound only with what it emits or releases. A lossless
// queue never holds more than its capacity: what a step emits beyond the credits it took
// waits in the edge's backlog, in order with the bound updates behind it, and the producer
// is not scheduled again until the backlog has drained into the queue.
// Nodes whose steps are cheap run in batches (one lock round trip per batch), and work
// is handed to another worker only when it would otherwise wait longer than a
// hand-over costs; see run_node() and kick().
#include "rgbdflow/graph/executor.hpp"

#include <unistd.h>

#include <algorithm>
#include <pthread.h>

#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "align.hpp"
#include "histogram.hpp"
#include "rgbdflow/graph/log.hpp"

namespace rgbdflow {

using detail::Clock;
using detail::QueuedPacket;

namespace {

/// glibc's adaptive mutex: spins briefly before sleeping in the kernel. The
/// scheduler's critical sections are a few hundred nanoseconds, so under contention
/// spinning wins over a futex sleep/wake per lock.
class AdaptiveMutex {
 public:
  AdaptiveMutex() {
    pthread_mutexattr_t attr;
    pthread_mutexattr_init(&attr);
    pthread_mutexattr_settype(&attr, PTHREAD_MUTEX_ADAPTIVE_NP);
    pthread_mutex_init(&m_, &attr);
    pthread_mutexattr_destroy(&attr);
  }
  ~AdaptiveMutex() { pthread_mutex_destroy(&m_); }
  AdaptiveMutex(const AdaptiveMutex&) = delete;
  AdaptiveMutex& operator=(const AdaptiveMutex&) = delete;
  void lock() { pthread_mutex_lock(&m_); }
  void unlock() { pthread_mutex_unlock(&m_); }
  bool try_lock() { return pthread_mutex_trylock(&m_) == 0; }

 private:
  pthread_mutex_t m_;
};

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr std::size_t kMaxWarningsPrinted = 10;

/// A source's batch stops once it has run this long, so a source that turns slow
/// does not hold its results back.
constexpr std::chrono::nanoseconds kSourceBatchWindow = std::chrono::microseconds(5);
/// Nodes whose steps take less than this on average run in batches.
constexpr std::chrono::nanoseconds kBatchBelow = std::chrono::microseconds(2);
/// Queued work is handed to an idle worker when it would otherwise wait this long.
constexpr std::chrono::nanoseconds kWakeAbove = std::chrono::microseconds(10);
/// A worker that left cheap work to a busy peer, or sleeps while a peer is active,
/// looks again after this long: the bound on what a misestimated step delays.
constexpr auto kDeclineRecheck = std::chrono::milliseconds(1);

}  // namespace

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
  std::uint64_t delivered = 0;
  std::uint64_t dropped_full = 0;
  std::uint64_t dropped_unmatched = 0;
  std::uint64_t late = 0;  // steps of the consumer formed without this optional partner
  std::size_t high_water = 0;
  std::size_t backlog_high_water = 0;
  detail::DurationHistogram latency;
  // Source lag (see EdgeMetrics::lag_ms): the sources upstream of this edge.
  std::vector<const NodeRt*> origins;
  detail::DurationHistogram lag;
  std::int64_t lag_last_ns = 0;
};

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
  bool lossy_output = false;        // an output edge drops when full: run one step at a time
  std::int64_t queued_cost_ns = 0;  // what it added to the ready queue's cost
  // metrics
  std::uint64_t steps = 0;
  std::uint64_t productive_steps = 0;  // steps that emitted something
  std::uint64_t messages_in = 0;
  std::uint64_t messages_out = 0;
  std::uint64_t warnings = 0;
  double busy_s = 0;
  detail::DurationHistogram proc;
};

/// Receives warnings of node code (implemented by the executor).
class WarningSink {
 public:
  virtual void warn(NodeRt& node, const std::string& message) = 0;

 protected:
  ~WarningSink() = default;
};

/// The Context handed to process()/flush(): the inputs of one step, buffered outputs.
class StepContext final : public Context {
 public:
  StepContext(NodeRt& node, std::vector<Packet>& inputs, PendingStep& step, const std::atomic<bool>& stop,
              WarningSink& warnings)
      : node_(node), inputs_(inputs), step_(step), stop_(stop), warnings_(warnings) {}

  [[nodiscard]] const Header& header() const override { return step_.header; }
  void finish() override { step_.finish = true; }
  [[nodiscard]] bool stop_requested() const override { return stop_.load(std::memory_order_relaxed); }
  void warn(const std::string& message) override { warnings_.warn(node_, message); }
  void set_total(std::int64_t total) override { total_ = total; }
  [[nodiscard]] std::int64_t total() const { return total_; }

 protected:
  [[nodiscard]] const Packet* input_packet(const PortDecl* port) const override {
    const int i = node_.spec->input_index(port);
    if (i < 0 || static_cast<std::size_t>(i) >= inputs_.size() || inputs_[i].empty()) return nullptr;
    return &inputs_[i];
  }
  void emit_packet(const PortDecl* port, Packet packet) override {
    const int i = node_.spec->output_index(port);
    if (i < 0) throw std::logic_error(std::string("emit on undeclared output port '") + port->name + "'");
    step_.outputs.emplace_back(i, std::move(packet));
  }
  void release_bound(const PortDecl* port, const Header& upto) override {
    const int i = node_.spec->output_index(port);
    if (i < 0) throw std::logic_error(std::string("release on undeclared output port '") + port->name + "'");
    step_.releases.emplace_back(i, upto);
  }

 private:
  NodeRt& node_;
  std::vector<Packet>& inputs_;
  PendingStep& step_;
  const std::atomic<bool>& stop_;
  WarningSink& warnings_;
  std::int64_t total_ = -1;
};

struct Executor::Impl final : WarningSink {
  const GraphDef graph;
  ExecutorOptions options;
  std::vector<std::unique_ptr<NodeRt>> nodes;
  std::vector<std::unique_ptr<EdgeRt>> edges;
  std::vector<std::unique_ptr<Extension>> extensions;

  mutable AdaptiveMutex mu;
  std::condition_variable_any cv;       // workers
  std::condition_variable_any done_cv;  // the supervisor in run()
  std::deque<NodeRt*> ready;
  std::size_t flushed_count = 0;
  int idle_workers = 0;

  /// What each worker is doing, for the decision to leave cheap work to a peer.
  struct WorkerState {
    bool idle = false;
    bool running = false;      // in node code, for about cost_ns since `since`
    std::int64_t cost_ns = 0;  // estimated duration of the batch it runs
    Clock::time_point since;
    void begin_unknown() {  // taps, flush: code of unknown duration
      running = true;
      cost_ns = std::numeric_limits<std::int32_t>::max();
      since = Clock::now();
    }
  };
  std::vector<WorkerState> worker_states;

  /// True when another worker will be back in the scheduler within kWakeAbove and
  /// the queued work is cheaper than that (mu held): handing it to this worker
  /// would cost more than waiting for the peer. A peer overdue on its estimate
  /// counts as busy, so a misestimated step delays queued work by at most
  /// kDeclineRecheck.
  [[nodiscard]] bool peer_will_take(const WorkerState& self) const {
    if (ready_cost_ns >= kWakeAbove.count()) return false;
    const auto now = Clock::now();
    for (const WorkerState& w : worker_states) {
      if (&w == &self || w.idle) continue;
      if (!w.running) return true;  // in the scheduler: back at the queue at once
      const auto elapsed = std::chrono::duration_cast<std::chrono::nanoseconds>(now - w.since).count();
      if (std::max(w.cost_ns, elapsed) + ready_cost_ns < kWakeAbove.count()) return true;
    }
    return false;
  }

  /// Estimated time [ns] the ready queue holds: the sum of its nodes' average step.
  std::int64_t ready_cost_ns = 0;

  /// Wakes an idle worker when queued work would otherwise wait for this thread.
  /// Workers do not notify on every enqueue: the enqueuing worker itself picks the
  /// front of the queue next. Before it goes off to run node code for about
  /// `busy_ns`, it wakes a helper when the work queued behind it is worth one: the
  /// queued work plus its own exceeds kWakeAbove. Work finer than that is cheaper to
  /// run on one thread than to hand over (a wake-up and cache traffic cost more than
  /// the steps themselves), so a chain of cheap nodes stays on one core while any
  /// node of real cost gets the other workers at once.
  ///
  /// Queued work too cheap to hand over still moves a worker that sleeps without a
  /// deadline into watching (a timed wait, see worker()): if this thread overruns
  /// its estimate, the watcher takes the work within kDeclineRecheck.
  void kick(std::int64_t busy_ns = std::numeric_limits<std::int64_t>::max() / 4) {
    if (idle_workers == 0) return;
    if (!flush_queue.empty() || (!ready.empty() && busy_ns + ready_cost_ns >= kWakeAbove.count())) {
      cv.notify_one();
    } else if (!ready.empty() && untimed_sleepers > 0) {
      cv.notify_all();  // notify_one might pick a watcher
    }
  }
  int untimed_sleepers = 0;  // idle workers waiting without a deadline
  bool all_done = false;
  bool stopping = false;
  std::atomic<bool> stop_flag{false};     // set by request_stop() / signals
  std::atomic<bool> stop_visible{false};  // what nodes see via ctx.stop_requested()
  std::vector<std::string> errors;        // every node failure (step or flush), in order
  bool interrupted = false;
  Clock::time_point start;
  // rate computation between snapshots (metrics thread only)
  mutable std::vector<std::uint64_t> last_steps;
  mutable Clock::time_point last_snapshot;

  Impl(const GraphDef& g, ExecutorOptions o) : graph(g), options(std::move(o)) {}

  // --- scheduling (mu held) ---------------------------------------------------

  static bool consumer_alive(const EdgeRt* e) {
    return !e->to->failed && !e->to->flushed && !e->to->flushing;
  }

  /// Steps the node may start now, limited by lossless downstream credits.
  [[nodiscard]] std::size_t credits(const NodeRt& n) const {
    std::size_t room = SIZE_MAX;
    for (const auto& port : n.out_edges)
      for (const EdgeRt* e : port) {
        if (e->policy != QueuePolicy::kBlock || !consumer_alive(e)) continue;
        if (!e->backlog.empty()) return 0;  // its last burst has not drained yet
        const std::size_t used = e->queue.size() + e->reserved;
        room = std::min(room, used >= e->capacity ? 0 : e->capacity - used);
      }
    return room;
  }

  [[nodiscard]] bool has_input_step(NodeRt& n) {
    // Cheap test without popping: some connected input has a message, or an
    // input bound moved so that alignment may drop/release. Exact check is in
    // the worker (align_step), which tolerates a spurious wake.
    bool all_ended = true;
    for (std::size_t i = 0; i < n.in_edges.size(); ++i) {
      const EdgeRt* e = n.in_edges[i];
      if (e == nullptr) continue;
      if (!e->queue.empty()) return true;
      all_ended = all_ended && e->ended;
    }
    return all_ended;  // lets the worker observe exhaustion
  }

  [[nodiscard]] bool startable(NodeRt& n) {
    if (n.failed || n.flushing || n.flushed || n.free_instances.empty()) return false;
    if (n.source) {
      if (n.source_finished) return false;
      if (stopping) return false;
    } else if (n.inputs_exhausted || n.waiting || !has_input_step(n)) {
      return false;
    }
    return credits(n) > 0;
  }

  /// Nothing to do for n now: already queued, or all its instances are running
  /// (a running node re-examines itself when its step ends).
  static bool busy(const NodeRt* n) {
    return n->queued || static_cast<std::size_t>(n->in_flight) >= n->instances.size();
  }

  void enqueue(NodeRt* n, bool front) {
    if (n->queued) return;
    if (startable(*n)) {
      n->queued = true;
      n->queued_cost_ns = n->step_ns_avg;
      ready_cost_ns += n->queued_cost_ns;
      if (front) {
        ready.push_front(n);
      } else {
        ready.push_back(n);
      }
    } else {
      maybe_finish(n);
    }
  }

  [[nodiscard]] bool finished_producing(const NodeRt& n) const {
    if (n.in_flight > 0 || n.flushing || n.flushed) return false;
    if (n.failed) return true;
    if (n.source) return n.source_finished || stopping;
    return n.inputs_exhausted;
  }

  /// Starts the flush of a node that will not run again (mu held; flush runs unlocked
  /// by the next free worker, from flush_queue).
  void maybe_finish(NodeRt* n) {
    if (!finished_producing(*n)) return;
    if (n->source && !n->source_finished) n->source_finished = true;
    n->flushing = true;
    flush_queue.push_back(n);
  }
  std::deque<NodeRt*> flush_queue;

  void record_failure(NodeRt& n, const std::string& message) {
    n.failed = true;
    errors.push_back(message);
    for (EdgeRt* e : n.in_edges)
      if (e) {
        e->queue.clear();
        e->backlog.clear();
      }
    n.inputs_exhausted = true;
    for (EdgeRt* e : n.in_edges)  // producers no longer need credits from this node
      if (e) enqueue(e->from, false);
    begin_stop();
  }

  void begin_stop() {
    if (stopping) return;
    stopping = true;
    stop_visible = true;
    for (auto& node : nodes)
      if (node->source) enqueue(node.get(), false);
  }

  /// Pushes one packet into an edge's queue by its policy (mu held). A lossless queue
  /// that is full (a step emitted more than the credit it took) puts it in the backlog.
  void deliver(EdgeRt& e, Packet p, Clock::time_point now) {
    if (!consumer_alive(&e)) return;
    switch (e.policy) {
      case QueuePolicy::kBlock:
        if (!e.backlog.empty() || e.queue.size() >= e.capacity) {
          e.backlog.push_back({std::move(p), now});
          e.backlog_high_water = std::max(e.backlog_high_water, e.backlog.size());
          ++e.delivered;
          return;
        }
        break;
      case QueuePolicy::kDropOldest:
        while (e.queue.size() >= e.capacity) {
          e.queue.pop_front();
          ++e.dropped_full;
        }
        break;
      case QueuePolicy::kLatest:
        e.dropped_full += e.queue.size();
        e.queue.clear();
        break;
    }
    e.queue.push_back({std::move(p), now});
    ++e.delivered;
    e.high_water = std::max(e.high_water, e.queue.size());
  }

  /// Moves the producer's progress bound forward, behind its backlog if it has one.
  static void advance_bound(EdgeRt& e, std::int64_t seq, std::int64_t stamp) {
    if (!e.backlog.empty()) {
      e.backlog.push_back({Packet{}, {}, seq, stamp, false});
      return;
    }
    e.bound_seq = std::max(e.bound_seq, seq);
    e.bound_stamp_ns = std::max(e.bound_stamp_ns, stamp);
  }

  /// The producer will emit nothing more: ends the edge, behind its backlog.
  static void end_edge(EdgeRt& e) {
    if (!e.backlog.empty()) {
      e.backlog.push_back({Packet{}, {}, -1, std::numeric_limits<std::int64_t>::min(), true});
      return;
    }
    e.ended = true;
  }

  /// Moves what the queue has room for from the backlog into it, applying the bound
  /// updates on the way (mu held). True when the consumer's view changed.
  static bool drain(EdgeRt& e) {
    bool changed = false;
    while (!e.backlog.empty()) {
      EdgeRt::Backlogged& b = e.backlog.front();
      if (!b.packet.empty()) {
        if (e.queue.size() >= e.capacity) break;
        e.queue.push_back({std::move(b.packet), b.enqueued});
        e.high_water = std::max(e.high_water, e.queue.size());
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

  using TapCall = std::pair<const std::function<void(const Packet&)>*, Packet>;

  /// Releases finished steps of `n` in the order they were formed (mu held).
  void release(NodeRt& n, std::vector<TapCall>& tap_calls, Clock::time_point now) {
    while (!n.pending.empty() && n.pending.front()->done) {
      PendingStep& s = *n.pending.front();
      for (auto& [port, packet] : s.outputs) {
        if (n.source) n.emitted.put(packet.header(), now);
        for (auto& tap : n.taps[port]) tap_calls.emplace_back(&tap, packet);
        const auto& out = n.out_edges[port];
        for (std::size_t k = 0; k < out.size(); ++k) {
          if (k + 1 == out.size()) {
            deliver(*out[k], std::move(packet), now);
          } else {
            deliver(*out[k], packet, now);
          }
        }
        ++n.messages_out;
      }
      // Progress bounds: what a port emitted, else (a skipped message) the step's
      // input header. A source's step header is synthetic, so only emissions count; a
      // port that emits later (Emits::kLater) moves only with emissions and releases.
      for (std::size_t port = 0; port < n.out_edges.size(); ++port) {
        std::int64_t seq = -1;
        std::int64_t stamp = std::numeric_limits<std::int64_t>::min();
        bool emitted = false;
        for (const auto& [p, packet] : s.outputs) {
          if (static_cast<std::size_t>(p) != port) continue;
          emitted = true;
          seq = std::max<std::int64_t>(seq, static_cast<std::int64_t>(packet.header().seq));
          stamp = std::max(stamp, packet.header().stamp_ns);
        }
        if (n.spec->outputs()[port].emits == Emits::kLater) {
          for (const auto& [p, h] : s.releases) {
            if (static_cast<std::size_t>(p) != port) continue;
            seq = std::max<std::int64_t>(seq, static_cast<std::int64_t>(h.seq));
            stamp = std::max(stamp, h.stamp_ns);
          }
        } else if (!emitted && !n.source) {
          seq = static_cast<std::int64_t>(s.header.seq);
          stamp = s.header.stamp_ns;
        }
        for (EdgeRt* e : n.out_edges[port]) {
          e->to->waiting = false;  // a delivery or a moved bound: alignment may progress
          if (e->policy == QueuePolicy::kBlock && e->reserved > 0) --e->reserved;
          advance_bound(*e, seq, stamp);
        }
      }
      if (s.finish) n.source_finished = true;
      if (!s.outputs.empty()) ++n.productive_steps;
      n.recycle(n.pending.front());
      n.pending.pop_front();
    }
  }

  void check_all_done() {
    if (flushed_count == nodes.size()) {
      all_done = true;
      cv.notify_all();
      done_cv.notify_all();
    }
  }

  // --- the worker --------------------------------------------------------------

  void warn(NodeRt& n, const std::string& message) override {
    std::lock_guard lk(mu);
    ++n.warnings;
    if (n.warnings <= kMaxWarningsPrinted) {
      print_warning("warning: node '" + n.def->name + "': " + message);
      if (n.warnings == kMaxWarningsPrinted)
        print_warning("warning: node '" + n.def->name + "': further warnings are only counted");
    }
  }

  void run_flush(NodeRt* n, std::unique_lock<AdaptiveMutex>& lk, WorkerState& self) {
    kick();
    self.begin_unknown();
    lk.unlock();
    std::vector<PendingStep> flushes(n->instances.size());
    std::vector<Packet> no_inputs(n->spec->inputs().size());
    std::vector<std::string> failures;
    for (std::size_t i = 0; i < n->instances.size(); ++i) {
      flushes[i].header.frame_id = n->frame;
      flushes[i].header.stamp_ns = wall_ns();
      StepContext ctx(*n, no_inputs, flushes[i], stop_visible, *this);
      try {
        n->instances[i]->flush(ctx);
      } catch (const std::exception& e) {
        failures.push_back(
            NodeError(n->def->name, n->def->type, 0, false, std::string("in flush: ") + e.what()).what());
      }
    }
    lk.lock();
    self.running = false;
    std::vector<TapCall> tap_calls;
    const auto now = Clock::now();
    for (auto& f : flushes)
      for (auto& [port, packet] : f.outputs) {
        for (EdgeRt* e : n->out_edges[port]) deliver(*e, packet, now);
        for (auto& tap : n->taps[port]) tap_calls.emplace_back(&tap, packet);
        ++n->messages_out;
      }
    if (!failures.empty()) {
      n->failed = true;
      errors.insert(errors.end(), failures.begin(), failures.end());
      begin_stop();
    }
    for (auto& port : n->out_edges)
      for (EdgeRt* e : port) {
        end_edge(*e);
        e->to->waiting = false;
      }
    n->flushing = false;
    n->flushed = true;
    ++flushed_count;
    for (auto& port : n->out_edges)
      for (EdgeRt* e : port) enqueue(e->to, true);
    check_all_done();
    call_taps(tap_calls, lk, self);
  }

  void call_taps(std::vector<TapCall>& calls, std::unique_lock<AdaptiveMutex>& lk, WorkerState& self) {
    if (calls.empty()) return;
    kick();
    self.begin_unknown();
    lk.unlock();
    for (auto& [fn, packet] : calls) {
      try {
        (*fn)(packet);
      } catch (const std::exception& e) {
        print_warning(std::string("warning: output tap failed: ") + e.what());
      }
    }
    calls.clear();
    lk.lock();
    self.running = false;
  }

  /// One formed step: its inputs (taken from the queues) and its pending entry.
  struct StepSlot {
    std::vector<Packet> inputs;
    std::vector<Clock::time_point> enqueued;
    PendingStep* step = nullptr;
    std::int64_t total = -1;  // what the node reported through set_total
    std::string failure;
    bool ran = false;
  };
  /// The steps a worker runs on one node between two critical sections.
  struct StepWork {
    std::vector<StepSlot> slots;
    std::size_t count = 0;
  };

  /// Source lag of a message with header `h` consumed from `e` at `now` (mu held): the
  /// largest among the sources upstream (none when no source emitted that seq and stamp
  /// recently).
  static void record_lag(EdgeRt& e, const Header& h, Clock::time_point now) {
    std::int64_t lag = -1;
    for (const NodeRt* src : e.origins) lag = std::max(lag, src->emitted.lag_ns(h, now));
    if (lag < 0) return;
    e.lag_last_ns = lag;
    e.lag.add(lag);
  }

  /// Forms the next step of `n` (mu held): aligns inputs, takes credits, appends a
  /// pending step. False when no step can start now. `now` is the dequeue time.
  bool form_step(NodeRt* n, StepSlot& w, Clock::time_point now) {
    if (credits(*n) == 0) return false;
    Header header;
    if (n->source) {
      if (n->source_finished || stopping) return false;
      header.seq = n->source_seq++;  // stamp: set when the step runs
      header.frame_id = n->frame;
      w.inputs.clear();
    } else {
      if (n->inputs_exhausted) return false;
      detail::AlignOutcome outcome;
      for (;;) {
        if (n->single_input >= 0 && n->def->align != AlignBy::kStamp) {
          // One connected input: no alignment, take the head.
          EdgeRt* e = n->in_edges[static_cast<std::size_t>(n->single_input)];
          if (!e->queue.empty()) {
            w.inputs.resize(n->in_edges.size());
            w.enqueued.resize(n->in_edges.size());
            w.inputs[static_cast<std::size_t>(n->single_input)] = std::move(e->queue.front().packet);
            w.enqueued[static_cast<std::size_t>(n->single_input)] = e->queue.front().enqueued;
            e->queue.pop_front();
            outcome = detail::AlignOutcome::kStep;
          } else {
            outcome = e->ended ? detail::AlignOutcome::kExhausted : detail::AlignOutcome::kWait;
          }
        } else {
          for (std::size_t i = 0; i < n->in_edges.size(); ++i) {
            if (const EdgeRt* e = n->in_edges[i]) {
              n->views[i].ended = e->ended;
              n->views[i].bound_seq = e->bound_seq;
              n->views[i].bound_stamp_ns = e->bound_stamp_ns;
              n->views[i].full =
                  n->lenient && e->policy == QueuePolicy::kBlock && e->queue.size() >= e->capacity;
            }
          }
          outcome =
              detail::align_step(n->views, n->def->align, n->def->align_tolerance_s, w.inputs, w.enqueued);
        }
        // Taken or dropped inputs made room: refill from the backlogs. A wait may be over
        // if a refill moved a queue or a bound.
        bool refilled = false;
        for (EdgeRt* e : n->in_edges)
          if (e && drain(*e)) refilled = true;
        if (outcome != detail::AlignOutcome::kWait || !refilled) break;
      }
      // Consumed or dropped inputs free credits upstream: the caller (form_batch)
      // gives the producers another look.
      if (outcome == detail::AlignOutcome::kExhausted) n->inputs_exhausted = true;
      if (outcome == detail::AlignOutcome::kWait) n->waiting = true;
      if (outcome != detail::AlignOutcome::kStep) return false;
      n->lenient = false;
      const Packet* first = nullptr;
      for (std::size_t i = 0; i < w.inputs.size(); ++i) {
        if (w.inputs[i].empty()) continue;
        if (!first) first = &w.inputs[i];
        ++n->messages_in;
        // A producer that read its clock after `now` may have taken the lock first.
        n->in_edges[i]->latency.add(std::max<std::int64_t>(
            0, std::chrono::duration_cast<std::chrono::nanoseconds>(now - w.enqueued[i]).count()));
        record_lag(*n->in_edges[i], w.inputs[i].header(), now);
      }
      if (first) header = first->header();
    }
    for (auto& port : n->out_edges)
      for (EdgeRt* e : port)
        if (e->policy == QueuePolicy::kBlock && consumer_alive(e)) ++e->reserved;
    PendingStep* step = n->new_step();
    step->header = std::move(header);
    n->pending.push_back(step);
    w.step = step;
    return true;
  }

  /// Forms up to `limit` steps of `n` into `w` (mu held); returns how many. `now`
  /// is the time the inputs leave their queues.
  std::size_t form_batch(NodeRt* n, StepWork& w, std::size_t limit, Clock::time_point now) {
    w.count = 0;
    while (w.count < limit) {
      if (w.slots.size() == w.count) w.slots.emplace_back();
      if (!form_step(n, w.slots[w.count], now)) break;
      ++w.count;
    }
    // Consumed or dropped inputs freed credits upstream: producers get another look
    // (also after a step that dropped inputs without forming).
    for (EdgeRt* e : n->in_edges)
      if (e && !busy(e->from)) enqueue(e->from, false);
    return w.count;
  }

  /// Accounts for a batch whose steps took `batch_ns` together (mu held), releases
  /// what is in order at `now`. True when a consumer became ready (queued at the front).
  bool complete_batch(NodeRt* n, StepWork& w, std::int64_t batch_ns, Clock::time_point now,
                      std::vector<TapCall>& tap_calls) {
    std::size_t ran = 0;
    for (std::size_t i = 0; i < w.count; ++i) ran += w.slots[i].ran ? 1 : 0;
    const std::int64_t step_ns = ran > 0 ? batch_ns / static_cast<std::int64_t>(ran) : 0;
    for (std::size_t i = 0; i < w.count; ++i) {
      StepSlot& slot = w.slots[i];
      if (slot.ran) {
        n->step_ns_avg = n->step_measured ? n->step_ns_avg + (step_ns - n->step_ns_avg) / 8 : step_ns;
        n->step_measured = true;
        n->proc.add(step_ns);
        ++n->steps;
        if (slot.total >= 0) n->total = slot.total;
      }
      slot.step->done = true;
      if (!slot.failure.empty()) record_failure(*n, slot.failure);
    }
    n->busy_s += static_cast<double>(batch_ns) * 1e-9;
    release(*n, tap_calls, now);
    return wake_downstream(*n);
  }

  /// Takes back the formed steps [from, w.count) of a source that have not run
  /// (mu held): they are the newest of its pending steps, their credits return and
  /// their sequence numbers will be formed again.
  void unform_tail(NodeRt* n, StepWork& w, std::size_t from) {
    for (std::size_t j = w.count; j-- > from;) {
      PendingStep* step = n->pending.back();
      n->pending.pop_back();
      n->recycle(step);
      --n->source_seq;
      for (auto& port : n->out_edges)
        for (EdgeRt* e : port)
          if (e->policy == QueuePolicy::kBlock && e->reserved > 0) --e->reserved;
    }
    w.count = from;
  }

  /// Runs steps of one node. For a node whose steps are cheap (kBatchBelow) and
  /// whose outputs are lossless, a worker forms a batch of steps in one critical
  /// section (as many as inputs and downstream credits allow, at most
  /// `options.batch`), runs them unlocked, and releases them and forms the next
  /// batch in the next critical section: one lock round trip and two clock reads per
  /// batch, not per step. Other nodes run one step at a time, where the lock costs
  /// nothing against the step. A source whose batch runs longer than
  /// kSourceBatchWindow stops it there and takes back the steps not yet run, so its
  /// results are not held back when it turns slow (a camera that blocks); a batch
  /// of another node that turns slow runs to its end (at most `batch` steps) and
  /// the node then runs one step at a time. The processing time of a step in a
  /// batch is its share of the batch. Instances of a `parallel` node take one step
  /// each, so they spread over workers.
  void run_node(NodeRt* n, std::unique_lock<AdaptiveMutex>& lk, StepWork& w, WorkerState& self) {
    if (!startable(*n)) {
      maybe_finish(n);
      return;
    }
    const int instance = n->free_instances.back();
    n->free_instances.pop_back();
    ++n->in_flight;
    const bool parallel = n->instances.size() > 1;
    auto batch_limit = [&] {
      const bool cheap = n->step_measured && n->step_ns_avg < kBatchBelow.count();
      return parallel || n->lossy_output || !cheap ? std::size_t{1} : std::max<std::size_t>(1, options.batch);
    };
    std::size_t limit = batch_limit();
    std::vector<TapCall> tap_calls;
    auto now = Clock::now();
    form_batch(n, w, limit, now);
    if (w.count > 0 && parallel) enqueue(n, false);  // another instance may start
    Node& node = *n->instances[instance];
    std::size_t ran = 0;
    while (w.count > 0) {
      self.running = true;
      self.cost_ns = n->step_ns_avg * static_cast<std::int64_t>(w.count);
      self.since = now;
      kick(self.cost_ns);
      lk.unlock();
      const auto t0 = Clock::now();
      bool skip = false;             // a step failed or a source finished: run no more
      std::size_t unrun = w.count;   // a source's batch stopped here (steps to take back)
      std::int64_t batch_wall0 = 0;  // a source's wall clock at its first step
      for (std::size_t i = 0; i < w.count; ++i) {
        StepSlot& slot = w.slots[i];
        slot.ran = false;
        slot.total = -1;
        slot.failure.clear();
        if (n->source) {
          if (i > 0 && !skip && stop_visible.load(std::memory_order_relaxed)) skip = true;
          if (skip) continue;  // source steps hold no inputs
          const std::int64_t wall = wall_ns();
          if (i == 0) {
            batch_wall0 = wall;
          } else if (wall - batch_wall0 > kSourceBatchWindow.count()) {
            unrun = i;
            break;
          }
          slot.step->header.stamp_ns = wall;
        } else if (skip) {
          for (auto& p : slot.inputs) p = Packet{};  // inputs of a step that will not run
          continue;
        }
        StepContext ctx(*n, slot.inputs, *slot.step, stop_visible, *this);
        try {
          node.process(ctx);
        } catch (const std::exception& e) {
          slot.failure = NodeError(n->def->name, n->def->type, slot.step->header.seq, true, e.what()).what();
        } catch (...) {
          slot.failure =
              NodeError(n->def->name, n->def->type, slot.step->header.seq, true, "unknown exception").what();
        }
        slot.ran = true;
        slot.total = ctx.total();
        for (auto& p : slot.inputs) p = Packet{};  // drop references outside the lock
        if (!slot.failure.empty() || (n->source && slot.step->finish)) skip = true;
      }
      now = Clock::now();
      lk.lock();
      self.running = false;
      const bool truncated = unrun < w.count;
      if (truncated) unform_tail(n, w, unrun);
      const bool woke = complete_batch(
          n, w, std::chrono::duration_cast<std::chrono::nanoseconds>(now - t0).count(), now, tap_calls);
      ran += w.count;
      w.count = 0;
      limit = std::min(limit, batch_limit());  // a node that turned slow stops batching
      // Depth first: when a consumer became ready, this worker goes on with it
      // (front of the queue) and another worker may take this node, so messages
      // cross the graph on one thread while the next ones are produced.
      if (!n->failed && !parallel && !woke && ran < limit && !truncated && tap_calls.empty())
        form_batch(n, w, limit - ran, now);
    }
    n->free_instances.push_back(instance);
    --n->in_flight;
    // Consumers were woken after each step and producers when inputs were taken;
    // only this node itself needs another look.
    enqueue(n, false);
    call_taps(tap_calls, lk, self);
  }

  /// Makes consumers of `n` ready; true when one was queued (at the front).
  bool wake_downstream(NodeRt& n) {
    bool woke = false;
    for (auto& port : n.out_edges)
      for (EdgeRt* e : port) {
        if (busy(e->to)) continue;
        enqueue(e->to, true);
        woke = woke || e->to->queued;
      }
    return woke;
  }

  /// Every worker idle, nothing queued or running, and the graph not done (mu held):
  /// no event can make a node runnable again. A join whose partner lags more than the
  /// queues in front of it hold does this.
  [[nodiscard]] bool stalled() const {
    if (all_done || !ready.empty() || !flush_queue.empty()) return false;
    if (static_cast<std::size_t>(idle_workers) != worker_states.size()) return false;
    for (const auto& n : nodes)
      if (n->in_flight > 0) return false;
    return true;
  }

  /// A stalled graph whose join waits for an optional partner in front of a full
  /// required queue: the partner lags more than that queue holds and can only come
  /// once the producer the full queue holds back runs again. The join's next step goes
  /// without it (counted as late on the partner's edge). False when no join can be
  /// relaxed (mu held).
  bool relax_stalled_join() {
    bool relaxed = false;
    for (auto& n : nodes) {
      if (n->source || !n->waiting || n->lenient || n->inputs_exhausted) continue;
      bool full_required = false;
      for (std::size_t i = 0; i < n->in_edges.size(); ++i) {
        const EdgeRt* e = n->in_edges[i];
        if (e && !n->views[i].optional && e->policy == QueuePolicy::kBlock && e->queue.size() >= e->capacity)
          full_required = true;
      }
      if (!full_required) continue;
      n->lenient = true;
      n->waiting = false;
      enqueue(n.get(), false);
      relaxed = relaxed || n->queued;
    }
    return relaxed;
  }

  /// Reports a stall as the graph's failure, naming what waits for what, and ends
  /// every node so that sinks flush what they have (mu held).
  void break_stall() {
    std::string why;
    for (const auto& e : edges) {
      const bool waited_on = e->to->waiting && e->queue.empty() && !e->ended;
      const bool full = e->policy == QueuePolicy::kBlock && e->queue.size() >= e->capacity;
      if (!waited_on && !full) continue;
      why += "\n  '" + e->def->from_node + "." + e->def->from_port + " -> " + e->def->to_node + "." +
             e->def->to_port + "': ";
      why += full ? "full (" + std::to_string(e->queue.size()) + "/" + std::to_string(e->capacity) + ")"
                  : "empty, '" + e->def->to_node + "' waits for seq " + std::to_string(e->bound_seq + 1);
    }
    const std::string message =
        "graph stalled: no node can run; a join waits for a partner that lags more than the queues in front "
        "of it hold (deepen the full queue or make the lagging input optional):" +
        why;
    errors.push_back(message);
    begin_stop();
    for (auto& n : nodes) {
      if (n->source) {
        n->source_finished = true;
      } else {
        for (EdgeRt* e : n->in_edges)
          if (e) {
            e->queue.clear();
            e->backlog.clear();
          }
        n->inputs_exhausted = true;
      }
      maybe_finish(n.get());
    }
    cv.notify_all();
  }

  void worker(WorkerState& self) {
    StepWork work;
    std::unique_lock lk(mu);
    for (;;) {
      for (;;) {
        if (all_done || !flush_queue.empty()) break;
        const bool declined = !ready.empty() && peer_will_take(self);
        if (!ready.empty() && !declined) break;
        // A worker that left queued work to a peer watches it (looks again after
        // kDeclineRecheck, in case the peer overruns its estimate or blocks); with
        // nothing queued it sleeps until kick() queues something.
        self.idle = true;
        ++idle_workers;
        if (declined) {
          cv.wait_for(lk, kDeclineRecheck);
        } else if (stalled()) {
          if (!relax_stalled_join()) break_stall();
        } else {
          ++untimed_sleepers;
          cv.wait(lk);
          --untimed_sleepers;
        }
        --idle_workers;
        self.idle = false;
      }
      if (!flush_queue.empty()) {
        NodeRt* n = flush_queue.front();
        flush_queue.pop_front();
        run_flush(n, lk, self);
        continue;
      }
      if (all_done) return;
      NodeRt* n = ready.front();
      ready.pop_front();
      n->queued = false;
      ready_cost_ns -= n->queued_cost_ns;
      run_node(n, lk, work, self);
    }
  }

  // --- metrics ------------------------------------------------------------------

  MetricsSnapshot snapshot_locked(bool final_snapshot) const {
    MetricsSnapshot s;
    s.graph = graph.name;
    const auto now = Clock::now();
    s.elapsed_s = std::chrono::duration<double>(now - start).count();
    const double dt = std::chrono::duration<double>(now - last_snapshot).count();
    if (last_steps.size() != nodes.size()) last_steps.assign(nodes.size(), 0);
    bool totals_known = true;
    std::int64_t total = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const NodeRt& n = *nodes[i];
      NodeMetrics m;
      m.name = n.def->name;
      m.type = n.def->type;
      m.steps = n.steps;
      m.messages_in = n.messages_in;
      m.messages_out = n.messages_out;
      m.warnings = n.warnings;
      m.proc_p50_ms = n.proc.quantile_ms(0.5);
      m.proc_p99_ms = n.proc.quantile_ms(0.99);
      m.busy_s = n.busy_s;
      if (final_snapshot) {
        m.rate_hz = s.elapsed_s > 0 ? static_cast<double>(n.steps) / s.elapsed_s : 0;
      } else {
        m.rate_hz = dt > 0 ? static_cast<double>(n.steps - last_steps[i]) / dt : 0;
        last_steps[i] = n.steps;
      }
      m.state = n.failed          ? NodeState::kFailed
                : n.flushed       ? NodeState::kFinished
                : n.in_flight > 0 ? NodeState::kRunning
                                  : NodeState::kIdle;
      if (n.source) {
        s.source_done += n.productive_steps;
        if (n.total < 0) totals_known = false;
        total += n.total;
      }
      s.nodes.push_back(std::move(m));
    }
    if (totals_known) s.source_total = total;
    if (!final_snapshot) last_snapshot = now;
    for (const auto& e : edges) {
      EdgeMetrics m;
      m.from = e->def->from_node + "." + e->def->from_port;
      m.to = e->def->to_node + "." + e->def->to_port;
      m.delivered = e->delivered;
      m.dropped_full = e->dropped_full;
      m.dropped_unmatched = e->dropped_unmatched;
      m.depth = e->queue.size();
      m.capacity = e->capacity;
      m.high_water = e->high_water;
      m.late = e->late;
      m.backlog_high_water = e->backlog_high_water;
      m.latency_p50_ms = e->latency.quantile_ms(0.5);
      m.latency_p99_ms = e->latency.quantile_ms(0.99);
      m.lag_ms = static_cast<double>(e->lag_last_ns) * 1e-6;
      m.lag_p50_ms = e->lag.quantile_ms(0.5);
      m.lag_p99_ms = e->lag.quantile_ms(0.99);
      s.lag_ms = std::max(s.lag_ms, m.lag_ms);
      s.edges.push_back(std::move(m));
    }
    return s;
  }

  void publish_metrics(const MetricsSnapshot& s) {
    if (options.on_metrics) options.on_metrics(s);
    for (auto& ext : extensions) {
      try {
        ext->on_metrics(s);
      } catch (const std::exception& e) {
        print_warning(std::string("warning: extension metrics failed: ") + e.what());
      }
    }
  }
};

namespace {

std::atomic<Executor*> g_signal_executor{nullptr};

/// The `publish:` entries go to the transport extension.
std::vector<PublishRequest> publish_requests_for(const std::string& extension, const GraphDef& graph) {
  if (extension == "dds") return graph.publish;
  return {};
}
std::atomic<int> g_signal_count{0};

extern "C" void rgbdflow_on_signal(int /*sig*/) {
  if (g_signal_count.fetch_add(1) >= 1) _exit(4);  // second signal: leave now, as "interrupted" (exit code 4)
  if (Executor* e = g_signal_executor.load()) e->request_stop();
}

}  // namespace

Executor::Executor(const GraphDef& graph, const Registry& registry, ExecutorOptions options)
    : impl_(std::make_unique<Impl>(graph, std::move(options))) {
  Impl& im = *impl_;
  std::map<std::string, NodeRt*> by_name;
  for (const NodeDef& def : im.graph.nodes) {
    const NodeType* type = registry.find(def.type);
    if (type == nullptr) throw GraphError({{def.loc, "unknown node type '" + def.type + "'"}});
    auto n = std::make_unique<NodeRt>();
    n->def = &def;
    n->type = type;
    n->spec = &type->spec;
    n->source = type->spec.is_source();
    n->frame = def.name;
    n->in_edges.assign(type->spec.inputs().size(), nullptr);
    n->out_edges.resize(type->spec.outputs().size());
    n->taps.resize(type->spec.outputs().size());
    n->views.resize(type->spec.inputs().size());
    by_name[def.name] = n.get();
    im.nodes.push_back(std::move(n));
  }
  for (const EdgeDef& def : im.graph.edges) {
    auto e = std::make_unique<EdgeRt>();
    e->def = &def;
    e->from = by_name.at(def.from_node);
    e->to = by_name.at(def.to_node);
    auto index_of = [](const std::vector<PortSpec>& ports, const std::string& name) {
      for (std::size_t i = 0; i < ports.size(); ++i)
        if (ports[i].name == name) return static_cast<int>(i);
      return -1;
    };
    e->from_port = index_of(e->from->spec->outputs(), def.from_port);
    e->to_port = index_of(e->to->spec->inputs(), def.to_port);
    if (e->from_port < 0 || e->to_port < 0)
      throw GraphError({{def.loc, "edge " + def.from_node + "." + def.from_port + " -> " + def.to_node + "." +
                                      def.to_port + " names an unknown port"}});
    e->policy = def.policy;
    e->capacity = def.policy == QueuePolicy::kLatest ? 1 : std::max<std::size_t>(1, def.queue);
    e->from->out_edges[e->from_port].push_back(e.get());
    if (e->policy != QueuePolicy::kBlock) e->from->lossy_output = true;
    e->to->in_edges[e->to_port] = e.get();
    im.edges.push_back(std::move(e));
  }
  // Source lag: the sources upstream of each edge (the graph is a DAG).
  std::map<const NodeRt*, std::vector<const NodeRt*>> upstream;
  std::function<const std::vector<const NodeRt*>&(const NodeRt*)> sources_of =
      [&](const NodeRt* n) -> const std::vector<const NodeRt*>& {
    if (auto it = upstream.find(n); it != upstream.end()) return it->second;
    std::vector<const NodeRt*> found;
    if (n->source) found.push_back(n);
    for (const EdgeRt* in : n->in_edges)
      if (in)
        for (const NodeRt* s : sources_of(in->from))
          if (std::find(found.begin(), found.end(), s) == found.end()) found.push_back(s);
    return upstream[n] = std::move(found);
  };
  for (auto& e : im.edges) e->origins = sources_of(e->from);
  for (auto& n : im.nodes) {
    int connected = 0;
    for (std::size_t i = 0; i < n->in_edges.size(); ++i) {
      if (n->in_edges[i]) {
        ++connected;
        n->single_input = static_cast<int>(i);
      }
    }
    if (connected != 1) n->single_input = -1;
    for (std::size_t i = 0; i < n->in_edges.size(); ++i) {
      detail::InputView& v = n->views[i];
      EdgeRt* e = n->in_edges[i];
      v.optional = n->spec->inputs()[i].optional;
      if (e) {
        v.queue = &e->queue;
        v.dropped_unmatched = &e->dropped_unmatched;
        v.late = &e->late;
      }
    }
  }
  // Output taps of tests/tools.
  for (auto& [where, fn] : im.options.taps) {
    const auto dot = where.find('.');
    auto it = by_name.find(where.substr(0, dot));
    if (dot == std::string::npos || it == by_name.end())
      throw std::invalid_argument("tap '" + where + "': expected node.port of this graph");
    const PortSpec* port = it->second->spec->find_output(where.substr(dot + 1));
    if (!port)
      throw std::invalid_argument("tap '" + where + "': node has no output '" + where.substr(dot + 1) + "'");
    it->second->taps[static_cast<std::size_t>(port - it->second->spec->outputs().data())].push_back(fn);
  }
  // Extensions are configured before any node is constructed.
  if (im.options.enable_extensions) {
    for (const auto& [name, ctx] : im.graph.extensions) {
      const ExtensionFactory* factory = registry.find_extension(name);
      if (factory == nullptr) throw GraphError({{ctx.loc, "extension '" + name + "' is not loaded"}});
      auto ext = (*factory)();
      const std::vector<PublishRequest> requests = publish_requests_for(name, im.graph);
      ext->configure(ctx, requests);
      for (const auto& r : requests) {
        auto tap = ext->tap(r);
        if (!tap) continue;
        NodeRt* n = by_name.at(r.node);
        const PortSpec* port = n->spec->find_output(r.port);
        if (!port)
          throw GraphError({{r.loc, "node '" + r.node + "' has no output '" + r.port + "' to publish"}});
        n->taps[static_cast<std::size_t>(port - n->spec->outputs().data())].push_back(
            [tap](const Packet& p) { tap->on_packet(p); });
      }
      im.extensions.push_back(std::move(ext));
    }
  }
  for (auto& n : im.nodes) {
    const int count = std::max(1, n->def->parallel);
    for (int i = 0; i < count; ++i) {
      NodeConfig cfg;
      cfg.name = n->def->name;
      cfg.type = n->def->type;
      cfg.params = n->def->params;
      cfg.output_dir = im.options.output_dir;
      cfg.instance = i;
      cfg.instances = count;
      for (std::size_t k = 0; k < n->in_edges.size(); ++k)
        if (n->in_edges[k]) cfg.connected_inputs.push_back(n->spec->inputs()[k].name);
      try {
        n->instances.push_back(n->type->create(cfg));
      } catch (const std::exception& e) {
        throw NodeError(n->def->name, n->def->type, 0, false,
                        std::string("construction failed: ") + e.what());
      }
      n->free_instances.push_back(count - 1 - i);
    }
  }
}

Executor::~Executor() {
  Executor* self = this;
  g_signal_executor.compare_exchange_strong(self, nullptr);
}

void Executor::request_stop() { impl_->stop_flag.store(true); }

MetricsSnapshot Executor::snapshot() const {
  std::lock_guard lk(impl_->mu);
  return impl_->snapshot_locked(true);
}

RunResult Executor::run() {
  Impl& im = *impl_;
  im.start = Clock::now();
  im.last_snapshot = im.start;
  {
    std::lock_guard lk(im.mu);
    if (im.nodes.empty()) im.all_done = true;
    for (auto& n : im.nodes) im.enqueue(n.get(), false);
  }
  const int threads = im.options.threads > 0
                          ? im.options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(threads));
  im.worker_states.resize(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i)
    workers.emplace_back([&im, i] { im.worker(im.worker_states[static_cast<std::size_t>(i)]); });

  // The supervisor: turns asynchronous stop requests into a graceful stop and
  // publishes metrics once per period.
  {
    const auto period = std::chrono::duration<double>(std::max(0.01, im.options.metrics_period_s));
    auto next_metrics = Clock::now() + std::chrono::duration_cast<Clock::duration>(period);
    std::unique_lock lk(im.mu);
    while (!im.all_done) {
      im.done_cv.wait_for(lk, std::chrono::milliseconds(20));
      if (im.stop_flag.load() && !im.stopping) {
        im.interrupted = true;
        im.begin_stop();
        im.cv.notify_all();
      }
      if (Clock::now() >= next_metrics && !im.all_done) {
        MetricsSnapshot s = im.snapshot_locked(false);
        lk.unlock();
        im.publish_metrics(s);
        lk.lock();
        next_metrics += std::chrono::duration_cast<Clock::duration>(period);
      }
    }
  }
  for (auto& t : workers) t.join();

  RunResult result;
  {
    std::lock_guard lk(im.mu);
    result.metrics = im.snapshot_locked(true);
    result.errors = im.errors;
    if (!im.errors.empty()) result.error = im.errors.front();
  }
  im.publish_metrics(result.metrics);
  for (auto& ext : im.extensions) {
    try {
      ext->on_stop();
    } catch (const std::exception& e) {
      print_warning(std::string("warning: extension stop failed: ") + e.what());
    }
  }
  result.status = !result.error.empty() ? RunStatus::kFailed
                  : im.interrupted      ? RunStatus::kInterrupted
                                        : RunStatus::kOk;
  return result;
}

void check_extensions(const GraphDef& graph, const Registry& registry) {
  std::vector<Diagnostic> diags;
  for (const auto& [name, ctx] : graph.extensions) {
    const ExtensionFactory* factory = registry.find_extension(name);
    if (factory == nullptr) {
      diags.push_back({ctx.loc, "extension '" + name + "' is not loaded"});
      continue;
    }
    try {
      (*factory)()->check(ctx, publish_requests_for(name, graph));
    } catch (const GraphError& e) {
      diags.insert(diags.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
  if (!diags.empty()) throw GraphError(std::move(diags));
}

SignalGuard::SignalGuard(Executor& executor) {
  g_signal_count = 0;
  g_signal_executor = &executor;
  struct sigaction sa {};
  sa.sa_handler = rgbdflow_on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

SignalGuard::~SignalGuard() {
  g_signal_executor = nullptr;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace rgbdflow
