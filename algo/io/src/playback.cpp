// The frame window and live-mode pacing of the dataset sources.
#include "rgbdflow/io/playback.hpp"

#include <algorithm>

namespace rgbdflow::io {

Playback::Playback(const PlaybackOptions& options, std::size_t available,
                   const std::function<double(std::size_t)>& stamp_s)
    : next_(static_cast<std::size_t>(std::max(0, options.start))), end_(available) {
  if (options.max_frames > 0) end_ = std::min(end_, next_ + static_cast<std::size_t>(options.max_frames));
  if (options.rate_hz > 0 && end_ > next_ + 1) {
    const double span_s = stamp_s(end_ - 1) - stamp_s(next_);  // > 0: stamps increase
    speed_ = options.rate_hz * span_s / static_cast<double>(end_ - 1 - next_);
    pacer_ = Pacer({speed_});
  }
}

std::string Playback::late_warning() const {
  if (pacer_.late() == 0) return "";
  return "rate_hz: " + std::to_string(pacer_.late()) + " frames left over 1 ms after their due time";
}

}  // namespace rgbdflow::io
