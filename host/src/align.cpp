// Input alignment (see align.hpp).
#include "rgbdflow/graph/align.hpp"

#include <cmath>
#include <utility>

namespace rgbdflow {

const char* align_by_name(AlignBy a) {
  static constexpr const char* kNames[] = {"seq", "stamp", "any"};  // by enumerator
  return kNames[static_cast<int>(a)];
}

namespace detail {

namespace {

constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max();

void drop_front(InputView& in) {
  in.queue->pop_front();
  if (in.dropped_unmatched) ++*in.dropped_unmatched;
}

std::int64_t head_seq(const InputView& in) {
  return static_cast<std::int64_t>(in.queue->front().packet.header().seq);
}

/// Smallest sequence number this input may still deliver; kInf when it never will.
std::int64_t lower_seq(const InputView& in) {
  if (!in.queue->empty()) return head_seq(in);
  if (in.ended) return kInf;
  return in.bound_seq + 1;
}

void take(InputView& in, std::size_t index, std::vector<Packet>& taken,
          std::vector<Clock::time_point>& enqueued) {
  taken[index] = std::move(in.queue->front().packet);
  enqueued[index] = in.queue->front().enqueued;
  in.queue->pop_front();
}

AlignOutcome align_any(std::vector<InputView>& inputs, std::vector<Packet>& taken,
                       std::vector<Clock::time_point>& enqueued) {
  // Oldest message first, so that interleaved streams keep their arrival order.
  std::size_t best = inputs.size();
  bool any_open = false;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    auto& in = inputs[i];
    if (in.queue == nullptr) continue;
    if (!in.queue->empty()) {
      if (best == inputs.size() || in.queue->front().enqueued < inputs[best].queue->front().enqueued)
        best = i;
    } else if (!in.ended) {
      any_open = true;
    }
  }
  if (best == inputs.size()) return any_open ? AlignOutcome::kWait : AlignOutcome::kExhausted;
  take(inputs[best], best, taken, enqueued);
  return AlignOutcome::kStep;
}

AlignOutcome align_seq(std::vector<InputView>& inputs, std::vector<Packet>& taken,
                       std::vector<Clock::time_point>& enqueued) {
  bool any_required = false;
  for (auto& in : inputs) any_required = any_required || (in.queue && !in.optional);
  for (;;) {
    std::int64_t target = any_required ? -1 : kInf;
    for (auto& in : inputs) {
      if (in.queue == nullptr) continue;
      if (any_required && !in.optional) target = std::max(target, lower_seq(in));
      if (!any_required) target = std::min(target, lower_seq(in));
    }
    if (target == kInf) {
      for (auto& in : inputs)
        while (in.queue && !in.queue->empty()) drop_front(in);
      return AlignOutcome::kExhausted;
    }
    bool complete = true;
    bool required_full = false;
    bool lagging = false;  // an optional partner may still come
    for (auto& in : inputs) {
      if (in.queue == nullptr) continue;
      while (!in.queue->empty() && head_seq(in) < target) drop_front(in);
      if (in.optional) {
        if (in.queue->empty() && !in.ended && in.bound_seq < target) lagging = true;
      } else if (in.queue->empty() || head_seq(in) != target) {
        complete = false;
      } else if (in.full) {
        required_full = true;
      }
    }
    // Wait for an optional partner while it may still come, unless a full required
    // queue says the graph stalled on it.
    if (lagging) {
      if (complete && required_full) {
        for (auto& in : inputs)  // the lagging partners, counted once
          if (in.queue && in.optional && in.queue->empty() && !in.ended && in.bound_seq < target && in.late)
            ++*in.late;
      } else {
        complete = false;
      }
    }
    if (!complete) {
      // A required head may have moved past target after drops: retry once more
      // only if some required input now shows a larger head.
      bool advanced = false;
      for (auto& in : inputs) {
        if (in.queue && !in.optional && lower_seq(in) > target) advanced = true;
      }
      if (advanced) continue;
      return AlignOutcome::kWait;
    }
    bool any_taken = false;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto& in = inputs[i];
      if (in.queue && !in.queue->empty() && head_seq(in) == target) {
        take(in, i, taken, enqueued);
        any_taken = true;
      }
    }
    if (!any_taken) continue;  // only optional inputs and none had target: try next
    return AlignOutcome::kStep;
  }
}

AlignOutcome align_stamp(std::vector<InputView>& inputs, double tolerance_s, std::vector<Packet>& taken,
                         std::vector<Clock::time_point>& enqueued) {
  const auto tol = static_cast<std::int64_t>(std::llround(tolerance_s * 1e9));
  std::size_t primary = inputs.size();
  for (std::size_t i = 0; i < inputs.size() && primary == inputs.size(); ++i)
    if (inputs[i].queue && !inputs[i].optional) primary = i;
  if (primary == inputs.size())
    for (std::size_t i = 0; i < inputs.size() && primary == inputs.size(); ++i)
      if (inputs[i].queue) primary = i;
  if (primary == inputs.size()) return AlignOutcome::kExhausted;
  for (;;) {
    auto& p = inputs[primary];
    if (p.queue->empty()) {
      if (!p.ended) return AlignOutcome::kWait;
      for (auto& in : inputs)
        while (in.queue && !in.queue->empty()) drop_front(in);
      return AlignOutcome::kExhausted;
    }
    const std::int64_t tp = p.queue->front().packet.header().stamp_ns;
    std::vector<int> choice(inputs.size(), -1);  // -1 wait, 0 absent, 1 take head
    bool drop_primary = false;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto& in = inputs[i];
      if (i == primary || in.queue == nullptr) continue;
      // Drop partners older than the window, and those farther than their successor.
      while (!in.queue->empty() && in.queue->front().packet.header().stamp_ns < tp - tol) drop_front(in);
      while (in.queue->size() >= 2 && std::llabs((*in.queue)[1].packet.header().stamp_ns - tp) <=
                                          std::llabs(in.queue->front().packet.header().stamp_ns - tp))
        drop_front(in);
      const bool decided = in.ended || in.bound_stamp_ns >= tp + tol ||
                           (!in.queue->empty() && in.queue->back().packet.header().stamp_ns >= tp);
      // An optional partner is not awaited when the graph stalled on the full primary queue.
      const bool give_up = !decided && in.optional && p.full;
      if (!decided && !give_up) continue;  // choice stays "wait"
      if (!in.queue->empty() && std::llabs(in.queue->front().packet.header().stamp_ns - tp) <= tol) {
        choice[i] = 1;
      } else {
        choice[i] = 0;
        if (give_up && in.late) ++*in.late;
        if (!in.optional) drop_primary = true;
      }
    }
    if (drop_primary) {
      drop_front(p);
      continue;
    }
    for (std::size_t i = 0; i < inputs.size(); ++i)
      if (i != primary && inputs[i].queue && choice[i] < 0) return AlignOutcome::kWait;
    take(p, primary, taken, enqueued);
    for (std::size_t i = 0; i < inputs.size(); ++i)
      if (choice[i] == 1) take(inputs[i], i, taken, enqueued);
    return AlignOutcome::kStep;
  }
}

}  // namespace

AlignOutcome align_step(std::vector<InputView>& inputs, AlignBy by, double tolerance_s,
                        std::vector<Packet>& taken, std::vector<Clock::time_point>& enqueued) {
  taken.assign(inputs.size(), Packet{});
  enqueued.assign(inputs.size(), Clock::time_point{});
  if (by == AlignBy::kAny) return align_any(inputs, taken, enqueued);
  // Inputs that join nothing: the oldest queued message is a step of its own; the join
  // runs over the others (alone inputs hidden), and its end waits for theirs.
  std::size_t alone = inputs.size();
  bool alone_open = false;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const InputView& in = inputs[i];
    if (!in.alone || in.queue == nullptr) continue;
    if (!in.queue->empty()) {
      if (alone == inputs.size() || in.queue->front().enqueued < inputs[alone].queue->front().enqueued)
        alone = i;
    } else if (!in.ended) {
      alone_open = true;
    }
  }
  if (alone != inputs.size()) {
    take(inputs[alone], alone, taken, enqueued);
    return AlignOutcome::kStep;
  }
  std::vector<std::pair<std::size_t, std::deque<QueuedPacket>*>> hidden;
  for (std::size_t i = 0; i < inputs.size(); ++i)
    if (inputs[i].alone && inputs[i].queue) hidden.emplace_back(i, std::exchange(inputs[i].queue, nullptr));
  const AlignOutcome joined = by == AlignBy::kStamp ? align_stamp(inputs, tolerance_s, taken, enqueued)
                                                    : align_seq(inputs, taken, enqueued);
  for (const auto& [i, q] : hidden) inputs[i].queue = q;
  return joined == AlignOutcome::kExhausted && alone_open ? AlignOutcome::kWait : joined;
}

}  // namespace detail
}  // namespace rgbdflow
