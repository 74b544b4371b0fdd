// A fixed log-scale histogram of durations for cheap p50/p99 (internal header).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace rgbdflow::detail {

/// 8 buckets per octave (bit arithmetic, no log): relative resolution ~12 %.
class DurationHistogram {
 public:
  void add(std::int64_t ns) {
    ++count_;
    ++buckets_[bucket(ns)];
  }
  /// Centre of the bucket holding quantile q, in milliseconds.
  [[nodiscard]] double quantile_ms(double q) const {
    if (count_ == 0) return 0;
    const auto target =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += buckets_[i];
      if (seen >= target) return centre_ns(i) * 1e-6;
    }
    return centre_ns(kBuckets - 1) * 1e-6;
  }

 private:
  static constexpr std::size_t kBuckets = 64 * 8;
  static std::size_t bucket(std::int64_t ns) {
    if (ns < 8) return ns < 0 ? 0 : static_cast<std::size_t>(ns);
    const auto u = static_cast<std::uint64_t>(ns);
    const int octave = 63 - __builtin_clzll(u);
    const auto sub = static_cast<std::size_t>((u >> (octave - 3)) & 7u);
    return static_cast<std::size_t>(octave) * 8 + sub;
  }
  static double centre_ns(std::size_t i) {
    if (i < 8) return static_cast<double>(i);
    const int octave = static_cast<int>(i / 8);
    const double lo = std::ldexp(8.0 + static_cast<double>(i % 8), octave - 3);
    return lo + std::ldexp(0.5, octave - 3);
  }
  std::uint64_t count_ = 0;
  std::array<std::uint32_t, kBuckets> buckets_{};
};

}  // namespace rgbdflow::detail
