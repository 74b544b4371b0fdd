// The supervisor (Executor::Impl): failure propagation (a failed node stops the
// sources and releases its producers), the asynchronous stop request, stall detection
// (a join whose partner lags beyond a full queue), metrics snapshots for observers,
// and the signal handlers.
#include <unistd.h>

#include <algorithm>
#include <csignal>

#include "executor_impl.hpp"
#include "rgbdflow/graph/log.hpp"

namespace rgbdflow {

using namespace detail;

void Executor::Impl::record_failure(NodeRt& n, const std::string& message) {
  n.failed = true;
  errors.push_back(message);
  for (EdgeRt* e : n.in_edges)
    if (e) clear(*e);
  n.inputs_exhausted = true;
  for (EdgeRt* e : n.in_edges)  // producers no longer need credits from this node
    if (e) enqueue(e->from, false);
  begin_stop();
}

void Executor::Impl::begin_stop() {
  if (stopping) return;
  stopping = true;
  stop_visible = true;
  for (auto& node : nodes)
    if (node->source) enqueue(node.get(), false);
}

void Executor::Impl::check_all_done() {
  if (flushed_count == nodes.size()) {
    all_done = true;
    cv.notify_all();
    done_cv.notify_all();
  }
}

/// Every worker idle, nothing queued or running, and the graph not done (mu held):
/// no event can make a node runnable again. A join whose partner lags more than the
/// queues in front of it hold does this.
bool Executor::Impl::stalled() const {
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
bool Executor::Impl::relax_stalled_join() {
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
void Executor::Impl::break_stall() {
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
        if (e) clear(*e);
      n->inputs_exhausted = true;
    }
    maybe_finish(n.get());
  }
  cv.notify_all();
}

// Turns asynchronous stop requests into a graceful stop and publishes metrics once per period.
void Executor::Impl::supervise() {
  const auto period = std::chrono::duration<double>(std::max(0.01, options.metrics_period_s));
  auto next_metrics = Clock::now() + std::chrono::duration_cast<Clock::duration>(period);
  Lock lk(mu);
  while (!all_done) {
    done_cv.wait_for(lk, std::chrono::milliseconds(20));
    if (stop_flag.load() && !stopping) {
      interrupted = true;
      begin_stop();
      cv.notify_all();
    }
    if (Clock::now() >= next_metrics && !all_done) {
      MetricsSnapshot s = snapshot_locked(false);
      lk.unlock();
      publish_metrics(s);
      lk.lock();
      next_metrics += std::chrono::duration_cast<Clock::duration>(period);
    }
  }
}

MetricsSnapshot Executor::Impl::snapshot_locked(bool final_snapshot) const {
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
    NodeMetrics m = n.m;
    m.proc_p50_ms = n.proc.quantile_ms(0.5);
    m.proc_p99_ms = n.proc.quantile_ms(0.99);
    if (final_snapshot) {
      m.rate_hz = s.elapsed_s > 0 ? static_cast<double>(m.steps) / s.elapsed_s : 0;
    } else {
      m.rate_hz = dt > 0 ? static_cast<double>(m.steps - last_steps[i]) / dt : 0;
      last_steps[i] = m.steps;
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
    EdgeMetrics m = e->m;
    m.depth = e->queue.size();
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

void Executor::Impl::publish_metrics(const MetricsSnapshot& s) {
  if (options.on_metrics) options.on_metrics(s);
  for (auto& ext : extensions) {
    try {
      ext->on_metrics(s);
    } catch (const std::exception& e) {
      print_warning(std::string("warning: extension metrics failed: ") + e.what());
    }
  }
}

namespace {

std::atomic<Executor*> g_signal_executor{nullptr};
std::atomic<int> g_signal_count{0};

extern "C" void rgbdflow_on_signal(int /*sig*/) {
  if (g_signal_count.fetch_add(1) >= 1) _exit(4);  // second signal: leave now, as "interrupted" (exit code 4)
  if (Executor* e = g_signal_executor.load()) e->request_stop();
}

}  // namespace

void detail::forget_signal_target(Executor* executor) {
  g_signal_executor.compare_exchange_strong(executor, nullptr);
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
