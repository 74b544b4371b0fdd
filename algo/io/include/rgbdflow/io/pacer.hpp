// Live-mode pacing of a source from its frame stamps (rate_hz of synthetic_rgbd and
// tum_rgbd): the frame stamped t is due at wall time T0 + (t - t0) / speed, with T0 and
// t0 taken at the first frame, so the stamps' own spacing (jitter, gaps) is kept.
// A source never holds a worker asleep for long: wait() sleeps at most `max_sleep`
// and returns false while the frame is not due; the source then returns without
// emitting and the runtime polls it again behind other ready work.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace rgbdflow::io {

class Pacer {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    double speed = 0;  ///< data seconds per wall second (rate_hz / the data's frame rate); <= 0: off
    std::chrono::nanoseconds max_sleep = std::chrono::milliseconds(1);  ///< longest sleep per call
  };

  explicit Pacer(Options options) : options_(options) {}

  [[nodiscard]] bool enabled() const { return options_.speed > 0; }

  /// Time until the frame stamped `stamp_s` is due (<= 0: due or late); the first
  /// frame asked about anchors the schedule and is due at once.
  std::chrono::nanoseconds due_in(double stamp_s, Clock::time_point now);

  /// True when the frame stamped `stamp_s` may be emitted now: due already, or due
  /// within max_sleep (slept until then). False after sleeping max_sleep: not yet.
  /// Always true when pacing is off.
  bool wait(double stamp_s);

  /// Frames emitted more than one max_sleep after they were due (the consumer or a
  /// full lossless queue held the source back).
  [[nodiscard]] std::uint64_t late() const { return late_; }

 private:
  Options options_;
  std::optional<Clock::time_point> wall0_;
  double stamp0_s_ = 0;
  std::uint64_t late_ = 0;
};

}  // namespace rgbdflow::io
