// Input alignment, shared by every host of nodes (the executor and the harness), so a
// node sees the same steps in a graph and in its unit test. Forms one step from a
// node's input queues: by sequence number, by nearest timestamp within a tolerance,
// or one message at a time; an input declared Joins::kAlone gives steps of its own
// beside any of these. Messages that can never be matched are dropped and
// counted; optional inputs without a partner are absent. Not for node code.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <limits>
#include <vector>

#include "rgbdflow/graph/message.hpp"

namespace rgbdflow {

/// How a node's inputs are joined into one step (`align:` in a graph file).
enum class AlignBy {
  kSeq,    ///< inputs of one step carry the same sequence number
  kStamp,  ///< nearest timestamps within a tolerance
  kAny,    ///< no alignment: one step per arriving message (other inputs absent)
};
const char* align_by_name(AlignBy a);

namespace detail {

using Clock = std::chrono::steady_clock;

struct QueuedPacket {
  Packet packet;
  Clock::time_point enqueued;
};

/// One input port's queue as the aligner sees it.
struct InputView {
  std::deque<QueuedPacket>* queue = nullptr;  ///< nullptr: port not connected
  bool optional = false;
  /// Joins::kAlone: joined with nothing; each message is a step of its own, and the
  /// node is not exhausted while this input may still deliver.
  bool alone = false;
  bool ended = false;  ///< producer finished: nothing more will arrive
  /// Producer's progress: it will never emit a message with seq <= bound_seq or
  /// stamp <= bound_stamp_ns again (a skipped or gated message releases partners).
  std::int64_t bound_seq = -1;
  std::int64_t bound_stamp_ns = std::numeric_limits<std::int64_t>::min();
  std::uint64_t* dropped_unmatched = nullptr;  ///< counter to increment on drops
  /// A required lossless queue at capacity in a graph that stalled: optional partners
  /// of its head are not awaited (the step goes without them, counted in `late`), so
  /// the queue's capacity bounds how far a partner may lag.
  bool full = false;
  std::uint64_t* late = nullptr;  ///< counter: steps formed without this optional partner
};

enum class AlignOutcome {
  kStep,       ///< `taken` holds one packet (or empty) per input
  kWait,       ///< a partner may still arrive
  kExhausted,  ///< no step can ever be formed again
};

/// On kStep, pops the step's packets and stores them in `taken` (index = input port;
/// empty Packet for an absent input) plus their enqueue times.
AlignOutcome align_step(std::vector<InputView>& inputs, AlignBy by, double tolerance_s,
                        std::vector<Packet>& taken, std::vector<Clock::time_point>& enqueued);

}  // namespace detail
}  // namespace rgbdflow
