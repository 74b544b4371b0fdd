// Which frames a dataset source emits and when: the window [start, start + max_frames)
// of the frames available, paced in live mode (rate_hz) by the frames' own stamps
// (see pacer.hpp). Shared by synthetic_rgbd and tum_rgbd.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rgbdflow/io/pacer.hpp"

namespace rgbdflow::io {

struct PlaybackOptions {
  int start = 0;       ///< first frame index
  int max_frames = 0;  ///< frames to emit from start on; 0 = all
  double rate_hz = 0;  ///< live mode: frames per second of wall time; 0 = as fast as possible
  /// Live mode, a frame the graph was too slow to take by the time its successor is due:
  ///  kWait: emitted late (the source falls behind the clock, no frame is lost);
  ///  kSkip: passed over, as a live sensor's driver drops it (counted): the graph gets
  ///    the newest due frame, so its lag stays bounded.
  enum class Late { kWait, kSkip };
  Late late = Late::kWait;
};

inline std::vector<std::pair<std::string, PlaybackOptions::Late>> late_names() {
  return {{"wait", PlaybackOptions::Late::kWait}, {"skip", PlaybackOptions::Late::kSkip}};
}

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
  /// The next frame's index; moves on. With Late::kSkip, first passes over every frame
  /// whose successor is already due (skipped()).
  std::size_t take();
  [[nodiscard]] std::size_t skipped() const { return skipped_; }
  /// Frames this playback emits in all: those taken and those left (falls with skips).
  [[nodiscard]] std::size_t expected() const { return taken_ + total(); }
  /// What to warn about at the end: frames emitted over 1 ms after their due time
  /// (the consumer held the source back) and frames skipped; empty when none.
  [[nodiscard]] std::string late_warning() const;

 private:
  std::size_t next_ = 0;
  std::size_t end_ = 0;  ///< one past the last frame emitted
  std::size_t taken_ = 0, skipped_ = 0;
  double speed_ = 0;
  bool skip_late_ = false;
  std::function<double(std::size_t)> stamp_s_;
  Pacer pacer_{{}};
};

}  // namespace rgbdflow::io
