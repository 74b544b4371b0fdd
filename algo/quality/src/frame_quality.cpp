// Per-frame quality and gating (see frame_quality.hpp).
#include "rgbdflow/quality/frame_quality.hpp"

#include <algorithm>
#include <cstdio>

namespace rgbdflow::wta {

double QualityGate::median(std::deque<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

FrameQuality QualityGate::evaluate(double sharpness, const std::optional<std::vector<PlaneArea>>& planes) {
  FrameQuality q;
  q.sharpness = sharpness;
  q.score = sharpness;
  const bool have_flat = planes.has_value();
  if (have_flat) {
    double a = 0, ae = 0;
    for (const auto& p : *planes) {
      const double k = o_.error_ref_depth_m > 0 && p.depth_m > 0 ? o_.error_ref_depth_m / p.depth_m : 1.0;
      a += p.area_m2, ae += p.area_m2 * p.rms_m * k * k;
    }
    if (a > 0) {
      q.rms_m = std::max(o_.min_error_m, ae / a);
      q.flatness_m = a / q.rms_m;
      q.score = sharpness / q.rms_m;
    } else {  // a plane input but no plane: nothing of the depth is usable
      q.score = 0;
    }
  }
  char buf[160];
  if (o_.min_sharpness > 0 && sharpness < o_.min_sharpness) {
    std::snprintf(buf, sizeof buf, "sharpness %.4f below %.4f", sharpness, o_.min_sharpness);
    q.gated = true, q.status = buf;
  } else if (o_.min_sharpness_ratio > 0 && !sharp_hist_.empty()) {
    const double m = median(sharp_hist_);
    if (sharpness < o_.min_sharpness_ratio * m) {
      std::snprintf(buf, sizeof buf, "sharpness %.4f below %.2f x median %.4f", sharpness,
                    o_.min_sharpness_ratio, m);
      q.gated = true, q.status = buf;
    }
  }
  if (!q.gated && have_flat) {
    if (o_.min_flatness_m > 0 && q.flatness_m < o_.min_flatness_m) {
      std::snprintf(buf, sizeof buf, "flatness %.1f m below %.1f m", q.flatness_m, o_.min_flatness_m);
      q.gated = true, q.status = buf;
    } else if (o_.min_flatness_ratio > 0 && !flat_hist_.empty()) {
      const double m = median(flat_hist_);
      if (q.flatness_m < o_.min_flatness_ratio * m) {
        std::snprintf(buf, sizeof buf, "flatness %.1f m below %.2f x median %.1f m", q.flatness_m,
                      o_.min_flatness_ratio, m);
        q.gated = true, q.status = buf;
      }
    }
  }
  const std::size_t h = static_cast<std::size_t>(std::max(1, o_.history));
  sharp_hist_.push_back(sharpness);
  if (sharp_hist_.size() > h) sharp_hist_.pop_front();
  if (have_flat) {
    flat_hist_.push_back(q.flatness_m);
    if (flat_hist_.size() > h) flat_hist_.pop_front();
  }
  return q;
}

}  // namespace rgbdflow::wta
