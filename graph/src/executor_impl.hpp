// The executor's shared state (internal header). One mutex (`mu`) guards every queue
// and node state; workers hold it only to form steps and to release their outputs,
// never while node code runs. The members are defined by concept:
//   edge.cpp        edges and credits (queue, backlog, progress bound)
//   steps.cpp       step forming and release in formation order, progress bounds
//   worker.cpp      the worker pool, batching and the hand-over policy
//   supervisor.cpp  failure propagation, stop, stall detection, metrics snapshots, signals
//   executor.cpp    construction from a GraphDef, extensions, run()
#pragma once

#include <pthread.h>

#include <atomic>
#include <condition_variable>
#include <deque>

#include "node_state.hpp"
#include "rgbdflow/graph/executor.hpp"

namespace rgbdflow {

namespace detail {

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

 private:
  pthread_mutex_t m_;
};

inline std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// A source's batch stops once it has run this long, so a source that turns slow
/// does not hold its results back.
inline constexpr std::chrono::nanoseconds kSourceBatchWindow = std::chrono::microseconds(5);
/// Nodes whose steps take less than this on average run in batches.
inline constexpr std::chrono::nanoseconds kBatchBelow = std::chrono::microseconds(2);
/// Queued work is handed to an idle worker when it would otherwise wait this long.
inline constexpr std::chrono::nanoseconds kWakeAbove = std::chrono::microseconds(10);
/// A worker that left cheap work to a busy peer, or sleeps while a peer is active,
/// looks again after this long: the bound on what a misestimated step delays.
inline constexpr auto kDeclineRecheck = std::chrono::milliseconds(1);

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

using TapCall = std::pair<const std::function<void(const Packet&)>*, Packet>;

/// The executor is going away: signals no longer reach it (supervisor.cpp).
void forget_signal_target(Executor* executor);

}  // namespace detail

struct Executor::Impl {
  using Lock = std::unique_lock<detail::AdaptiveMutex>;
  using NodeRt = detail::NodeRt;
  using EdgeRt = detail::EdgeRt;
  using Clock = detail::Clock;
  class StepContext;

  const GraphDef graph;
  ExecutorOptions options;
  std::vector<std::unique_ptr<NodeRt>> nodes;
  std::vector<std::unique_ptr<EdgeRt>> edges;
  std::vector<std::unique_ptr<Extension>> extensions;

  mutable detail::AdaptiveMutex mu;
  std::condition_variable_any cv;       // workers
  std::condition_variable_any done_cv;  // the supervisor in run()
  std::deque<NodeRt*> ready;
  std::int64_t ready_cost_ns = 0;  // estimated time the ready queue holds: the sum of its nodes' average step
  std::deque<NodeRt*> flush_queue;
  std::size_t flushed_count = 0;
  std::vector<detail::WorkerState> worker_states;
  int idle_workers = 0;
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
  void build(const Registry& registry);  // executor.cpp

  // --- steps.cpp (mu held) -----------------------------------------------------
  [[nodiscard]] bool startable(NodeRt& n) const;
  void enqueue(NodeRt* n, bool front);
  void maybe_finish(NodeRt* n);
  bool form_step(NodeRt* n, detail::StepSlot& w, Clock::time_point now);
  std::size_t form_batch(NodeRt* n, detail::StepWork& w, std::size_t limit, Clock::time_point now);
  void release(NodeRt& n, std::vector<detail::TapCall>& tap_calls, Clock::time_point now);
  bool complete_batch(NodeRt* n, detail::StepWork& w, std::int64_t batch_ns, Clock::time_point now,
                      std::vector<detail::TapCall>& tap_calls);
  void unform_tail(NodeRt* n, detail::StepWork& w, std::size_t from);
  bool wake_downstream(NodeRt& n);

  // --- worker.cpp ----------------------------------------------------------------
  void worker(detail::WorkerState& self);
  [[nodiscard]] bool peer_will_take(const detail::WorkerState& self) const;
  void kick(std::int64_t busy_ns = std::numeric_limits<std::int64_t>::max() / 4);
  void run_node(NodeRt* n, Lock& lk, detail::StepWork& w, detail::WorkerState& self);
  void run_flush(NodeRt* n, Lock& lk, detail::WorkerState& self);
  void call_taps(std::vector<detail::TapCall>& calls, Lock& lk, detail::WorkerState& self);
  void warn(NodeRt& n, const std::string& message);  // takes mu

  // --- supervisor.cpp --------------------------------------------------------------
  void supervise();  // the thread in run(), until every node has flushed
  void record_failure(NodeRt& n, const std::string& message);
  void begin_stop();
  void check_all_done();
  [[nodiscard]] bool stalled() const;
  bool relax_stalled_join();
  void break_stall();
  [[nodiscard]] MetricsSnapshot snapshot_locked(bool final_snapshot) const;
  void publish_metrics(const MetricsSnapshot& s);
};

/// The Context handed to process()/flush(): the inputs of one step, buffered outputs.
class Executor::Impl::StepContext final : public Context {
 public:
  StepContext(NodeRt& node, std::vector<Packet>& inputs, detail::PendingStep& step, Executor::Impl& ex)
      : node_(node), inputs_(inputs), step_(step), ex_(ex) {}

  [[nodiscard]] const Header& header() const override { return step_.header; }
  void finish() override { step_.finish = true; }
  [[nodiscard]] bool stop_requested() const override {
    return ex_.stop_visible.load(std::memory_order_relaxed);
  }
  void warn(const std::string& message) override { ex_.warn(node_, message); }
  void set_total(std::int64_t total) override { total_ = total; }
  [[nodiscard]] std::int64_t total() const { return total_; }

 protected:
  [[nodiscard]] const Packet* input_packet(const PortDecl* port) const override;
  void emit_packet(const PortDecl* port, Packet packet) override;
  void release_bound(const PortDecl* port, const Header& upto) override;
  [[nodiscard]] std::int64_t complete_upto(const PortDecl* port) const override;

 private:
  NodeRt& node_;
  std::vector<Packet>& inputs_;
  detail::PendingStep& step_;
  Executor::Impl& ex_;
  std::int64_t total_ = -1;
};

}  // namespace rgbdflow
