// Which frames a dataset source emits and when: the window [start, start + max_frames)
// of the frames available, paced in live mode (rate_hz) by the frames' own stamps
// (see pacer.hpp). Shared by synthetic_rgbd and tum_rgbd.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "rgbdflow/io/pacer.hpp"

namespace rgbdflow::io {

struct PlaybackOptions {
  int start = 0;       ///< first frame index
  int max_frames = 0;  ///< frames to emit from start on; 0 = all
  double rate_hz = 0;  ///< live mode: frames per second of wall time; 0 = as fast as possible
};

class Playback {
 public:
  /// `available` frames, frame i stamped `stamp_s(i)` (increasing). In live mode the
  /// speed is rate_hz over the window's mean frame rate, so the stamps' jitter and gaps
  /// are kept: speed = rate_hz (t_last - t_first) / (frames - 1).
  Playback(const PlaybackOptions& options, std::size_t available,
           const std::function<double(std::size_t)>& stamp_s);

  [[nodiscard]] std::size_t total() const { return end_ > next_ ? end_ - next_ : 0; }  ///< frames left
  [[nodiscard]] bool done() const { return next_ >= end_; }
  [[nodiscard]] std::size_t next() const { return next_; }  ///< index of the next frame
  [[nodiscard]] double speed() const { return speed_; }     ///< data s per wall s; 0: not paced
  /// True when the next frame, stamped `stamp_s`, may be emitted now (Pacer::wait):
  /// false means not due yet, the source returns and is polled again.
  bool due(double stamp_s) { return pacer_.wait(stamp_s); }
  /// The next frame's index; moves on.
  std::size_t take() { return next_++; }
  /// What to warn about at the end: frames emitted over 1 ms after their due time
  /// (the consumer held the source back); empty when none.
  [[nodiscard]] std::string late_warning() const;

 private:
  std::size_t next_ = 0;
  std::size_t end_ = 0;  ///< one past the last frame emitted
  double speed_ = 0;
  Pacer pacer_{{}};
};

}  // namespace rgbdflow::io
