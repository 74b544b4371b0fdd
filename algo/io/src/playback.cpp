// The frame window and live-mode pacing of the dataset sources.
#include "rgbdflow/io/playback.hpp"

#include <algorithm>

namespace rgbdflow::io {

Playback::Playback(const PlaybackOptions& options, std::size_t available,
                   const std::function<double(std::size_t)>& stamp_s)
    : next_(static_cast<std::size_t>(std::max(0, options.start))),
      end_(available),
      skip_late_(options.late == PlaybackOptions::Late::kSkip),
      stamp_s_(stamp_s) {
  if (options.max_frames > 0) end_ = std::min(end_, next_ + static_cast<std::size_t>(options.max_frames));
  if (options.rate_hz > 0 && end_ > next_ + 1) {
    const double span_s = stamp_s(end_ - 1) - stamp_s(next_);  // > 0: stamps increase
    speed_ = options.rate_hz * span_s / static_cast<double>(end_ - 1 - next_);
    pacer_ = Pacer({speed_});
  }
}

std::size_t Playback::take() {
  if (skip_late_ && pacer_.enabled()) {
    const auto now = Pacer::Clock::now();
    while (next_ + 1 < end_ && pacer_.due_in(stamp_s_(next_ + 1), now) <= std::chrono::nanoseconds::zero()) {
      ++next_;
      ++skipped_;
    }
  }
  ++taken_;
  return next_++;
}

std::string Playback::late_warning() const {
  std::string w;
  if (pacer_.late() > 0)
    w = "rate_hz: " + std::to_string(pacer_.late()) + " frames left over 1 ms after their due time";
  if (skipped_ > 0)
    w += (w.empty() ? "rate_hz: " : "; ") + std::to_string(skipped_) +
         " frames skipped (late: skip), the graph being slower than the source";
  return w;
}

}  // namespace rgbdflow::io
