// Step forming and release (Executor::Impl, mu held). A node is started only when its
// inputs align and every lossless downstream queue has a free credit for each step.
// Steps of one node wait in its pending queue and are released in the order they were
// formed, which keeps `parallel: N` outputs in sequence order. After each step the
// producer's progress bound (seq, stamp) moves forward on its output edges, so a
// skipped or gated message releases its partners; a port declared Emits::kLater moves
// its bound only with what it emits or releases.
#include <algorithm>
#include <limits>

#include "executor_impl.hpp"

namespace rgbdflow {

using namespace detail;

namespace {

/// Nothing to do for n now: already queued, or all its instances are running
/// (a running node re-examines itself when its step ends).
bool busy(const NodeRt* n) {
  return n->queued || static_cast<std::size_t>(n->in_flight) >= n->instances.size();
}

/// Cheap test without popping: some connected input has a message, or every input
/// ended (the worker observes exhaustion). The exact check is align_step's, which
/// tolerates a spurious wake.
bool has_input_step(const NodeRt& n) {
  bool all_ended = true;
  for (const EdgeRt* e : n.in_edges) {
    if (e == nullptr) continue;
    if (!e->queue.empty()) return true;
    all_ended = all_ended && e->ended;
  }
  return all_ended;
}

bool finished_producing(const NodeRt& n, bool stopping) {
  if (n.in_flight > 0 || n.flushing || n.flushed) return false;
  if (n.failed) return true;
  if (n.source) return n.source_finished || stopping;
  return n.inputs_exhausted;
}

}  // namespace

const Packet* Executor::Impl::StepContext::input_packet(const PortDecl* port) const {
  const int i = node_.spec->input_index(port);
  if (i < 0 || static_cast<std::size_t>(i) >= inputs_.size() || inputs_[i].empty()) return nullptr;
  return &inputs_[i];
}

void Executor::Impl::StepContext::emit_packet(const PortDecl* port, Packet packet) {
  const int i = node_.spec->output_index(port);
  if (i < 0) throw std::logic_error(std::string("emit on undeclared output port '") + port->name + "'");
  step_.outputs.emplace_back(i, std::move(packet));
}

void Executor::Impl::StepContext::release_bound(const PortDecl* port, const Header& upto) {
  const int i = node_.spec->output_index(port);
  if (i < 0) throw std::logic_error(std::string("release on undeclared output port '") + port->name + "'");
  step_.releases.emplace_back(i, upto);
}

std::int64_t Executor::Impl::StepContext::complete_upto(const PortDecl* port) const {
  const int i = node_.spec->input_index(port);
  if (i < 0 || static_cast<std::size_t>(i) >= step_.complete_upto.size()) return -1;
  return step_.complete_upto[static_cast<std::size_t>(i)];
}

bool Executor::Impl::startable(NodeRt& n) const {
  if (n.failed || n.flushing || n.flushed || n.free_instances.empty()) return false;
  if (n.source) {
    if (n.source_finished || stopping) return false;
  } else if (n.inputs_exhausted || n.waiting || !has_input_step(n)) {
    return false;
  }
  return credits(n) > 0;
}

void Executor::Impl::enqueue(NodeRt* n, bool front) {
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

/// Starts the flush of a node that will not run again (mu held; flush runs unlocked
/// by the next free worker, from flush_queue).
void Executor::Impl::maybe_finish(NodeRt* n) {
  if (!finished_producing(*n, stopping)) return;
  if (n->source && !n->source_finished) n->source_finished = true;
  n->flushing = true;
  flush_queue.push_back(n);
}

/// Releases finished steps of `n` in the order they were formed (mu held).
void Executor::Impl::release(NodeRt& n, std::vector<TapCall>& tap_calls, Clock::time_point now) {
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
      ++n.m.messages_out;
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
        return_credit(*e);
        advance_bound(*e, seq, stamp);
      }
    }
    if (s.finish) n.source_finished = true;
    if (!s.outputs.empty()) ++n.productive_steps;
    n.recycle(n.pending.front());
    n.pending.pop_front();
  }
}

/// Forms the next step of `n` (mu held): aligns inputs, takes credits, appends a
/// pending step. False when no step can start now. `now` is the dequeue time.
bool Executor::Impl::form_step(NodeRt* n, StepSlot& w, Clock::time_point now) {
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
      ++n->m.messages_in;
      // A producer that read its clock after `now` may have taken the lock first.
      n->in_edges[i]->latency.add(std::max<std::int64_t>(
          0, std::chrono::duration_cast<std::chrono::nanoseconds>(now - w.enqueued[i]).count()));
      record_lag(*n->in_edges[i], w.inputs[i].header(), now);
    }
    if (first) header = first->header();
  }
  take_credits(*n);
  PendingStep* step = n->new_step();
  step->header = std::move(header);
  // How far each input is complete after this step's inputs left their queues: the
  // producer's bound, less a message still queued (queues hold seq order).
  step->complete_upto.assign(n->in_edges.size(), -1);
  for (std::size_t i = 0; i < n->in_edges.size(); ++i)
    if (const EdgeRt* e = n->in_edges[i]) {
      std::int64_t c = e->ended && e->queue.empty() && e->backlog.empty()
                           ? std::numeric_limits<std::int64_t>::max()
                           : e->bound_seq;
      if (!e->queue.empty())
        c = std::min(c, static_cast<std::int64_t>(e->queue.front().packet.header().seq) - 1);
      step->complete_upto[i] = c;
    }
  n->pending.push_back(step);
  w.step = step;
  return true;
}

/// Forms up to `limit` steps of `n` into `w` (mu held); returns how many. `now`
/// is the time the inputs leave their queues.
std::size_t Executor::Impl::form_batch(NodeRt* n, StepWork& w, std::size_t limit, Clock::time_point now) {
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
bool Executor::Impl::complete_batch(NodeRt* n, StepWork& w, std::int64_t batch_ns, Clock::time_point now,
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
      ++n->m.steps;
      if (slot.total >= 0) n->total = slot.total;
    }
    slot.step->done = true;
    if (!slot.failure.empty()) record_failure(*n, slot.failure);
  }
  n->m.busy_s += static_cast<double>(batch_ns) * 1e-9;
  release(*n, tap_calls, now);
  return wake_downstream(*n);
}

/// Takes back the formed steps [from, w.count) of a source that have not run
/// (mu held): they are the newest of its pending steps, their credits return and
/// their sequence numbers will be formed again.
void Executor::Impl::unform_tail(NodeRt* n, StepWork& w, std::size_t from) {
  for (std::size_t j = w.count; j-- > from;) {
    PendingStep* step = n->pending.back();
    n->pending.pop_back();
    n->recycle(step);
    --n->source_seq;
    for (auto& port : n->out_edges)
      for (EdgeRt* e : port) return_credit(*e);
  }
  w.count = from;
}

/// Makes consumers of `n` ready; true when one was queued (at the front).
bool Executor::Impl::wake_downstream(NodeRt& n) {
  bool woke = false;
  for (auto& port : n.out_edges)
    for (EdgeRt* e : port) {
      if (busy(e->to)) continue;
      enqueue(e->to, true);
      woke = woke || e->to->queued;
    }
  return woke;
}

}  // namespace rgbdflow
