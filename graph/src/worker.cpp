// The worker pool (Executor::Impl): a fixed set of threads that take ready nodes,
// form their steps, run node code unlocked and release the results. Nodes whose steps
// are cheap run in batches (one lock round trip per batch), and work is handed to
// another worker only when it would otherwise wait longer than a hand-over costs; see
// run_node() and kick().
#include <algorithm>

#include "executor_impl.hpp"
#include "rgbdflow/graph/log.hpp"

namespace rgbdflow {

using namespace detail;

namespace {
constexpr std::size_t kMaxWarningsPrinted = 10;
}  // namespace

/// True when another worker will be back in the scheduler within kWakeAbove and
/// the queued work is cheaper than that (mu held): handing it to this worker
/// would cost more than waiting for the peer. A peer overdue on its estimate
/// counts as busy, so a misestimated step delays queued work by at most
/// kDeclineRecheck.
bool Executor::Impl::peer_will_take(const WorkerState& self) const {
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

/// Before this worker runs node code for about `busy_ns`, wakes an idle worker when
/// the work queued behind it plus its own exceeds kWakeAbove (docs/architecture.md,
/// "Handing work over only when it pays"); the enqueuing worker itself takes the
/// front of the queue next. Cheaper queued work still moves a worker that sleeps
/// without a deadline into watching (a timed wait, see worker()), so it is taken
/// within kDeclineRecheck if this thread overruns its estimate.
void Executor::Impl::kick(std::int64_t busy_ns) {
  if (idle_workers == 0) return;
  if (!flush_queue.empty() || (!ready.empty() && busy_ns + ready_cost_ns >= kWakeAbove.count())) {
    cv.notify_one();
  } else if (!ready.empty() && untimed_sleepers > 0) {
    cv.notify_all();  // notify_one might pick a watcher
  }
}

void Executor::Impl::warn(NodeRt& n, const std::string& message) {
  std::lock_guard lk(mu);
  ++n.m.warnings;
  if (n.m.warnings <= kMaxWarningsPrinted) {
    print_warning("warning: node '" + n.def->name + "': " + message);
    if (n.m.warnings == kMaxWarningsPrinted)
      print_warning("warning: node '" + n.def->name + "': further warnings are only counted");
  }
}

void Executor::Impl::run_flush(NodeRt* n, Lock& lk, WorkerState& self) {
  kick();
  self.begin_unknown();
  lk.unlock();
  std::vector<PendingStep> flushes(n->instances.size());
  std::vector<Packet> no_inputs(n->spec->inputs().size());
  std::vector<std::string> failures;
  for (std::size_t i = 0; i < n->instances.size(); ++i) {
    flushes[i].header.frame_id = n->frame;
    flushes[i].header.stamp_ns = wall_ns();
    StepContext ctx(*n, no_inputs, flushes[i], *this);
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
      ++n->m.messages_out;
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

void Executor::Impl::call_taps(std::vector<TapCall>& calls, Lock& lk, WorkerState& self) {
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

/// Runs steps of one node: a batch (at most `options.batch`) for a node whose steps
/// average under kBatchBelow and whose outputs are lossless, else one step; formed
/// and released in critical sections, run unlocked (docs/architecture.md, "Batches of
/// cheap steps"). A source's batch stops after kSourceBatchWindow and its unrun steps
/// are taken back; another node's batch that turns slow runs to its end, then the
/// node runs one step at a time. Instances of a `parallel` node take one step each.
void Executor::Impl::run_node(NodeRt* n, Lock& lk, StepWork& w, WorkerState& self) {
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
      StepContext ctx(*n, slot.inputs, *slot.step, *this);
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

void Executor::Impl::worker(WorkerState& self) {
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

}  // namespace rgbdflow
