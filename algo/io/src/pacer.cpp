// Live-mode pacing: a due time per frame stamp, short sleeps only.
#include "rgbdflow/io/pacer.hpp"

#include <cmath>
#include <thread>

namespace rgbdflow::io {

std::chrono::nanoseconds Pacer::due_in(double stamp_s, Clock::time_point now) {
  if (!wall0_) {
    wall0_ = now;
    stamp0_s_ = stamp_s;
  }
  const auto offset = std::chrono::nanoseconds(std::llround((stamp_s - stamp0_s_) / options_.speed * 1e9));
  return *wall0_ + offset - now;
}

bool Pacer::wait(double stamp_s) {
  if (!enabled()) return true;
  const auto left = due_in(stamp_s, Clock::now());
  if (left <= std::chrono::nanoseconds::zero()) {
    if (-left > options_.max_sleep) ++late_;
    return true;
  }
  std::this_thread::sleep_for(std::min(left, options_.max_sleep));
  return left <= options_.max_sleep;
}

}  // namespace rgbdflow::io
