// Per-frame winner-take-all quality: combines the spectral sharpness of the colour
// image with the flatness of the frame's planes (area / depth error) and gates frames
// under absolute or relative thresholds.
//   frame flatness  F = sum_i A_i / rms_w,  rms_w = sum_i A_i rms_i / sum_i A_i  [m]
//   score           s = sharpness / rms_w   (sharpness alone when there are no planes)
//   gated           sharpness < min_sharpness, or < min_sharpness_ratio * median of the
//                   previous `history` frames' sharpness, or likewise for F.
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace rgbdflow::wta {

struct GateOptions {
  double min_sharpness = 0;        ///< absolute gate, 0: off
  double min_sharpness_ratio = 0;  ///< relative to the running median, 0: off
  double min_flatness_m = 0;       ///< absolute gate on F [m], 0: off
  double min_flatness_ratio = 0;   ///< relative to the running median of F, 0: off
  int history = 15;                ///< frames in the running medians
  double min_error_m = 1e-4;       ///< floor of rms_w [m]
};

struct PlaneArea {
  double area_m2 = 0;
  double rms_m = 0;
};

struct FrameQuality {
  double score = 0;
  double sharpness = 0;
  double flatness_m = 0;  ///< F, 0 without planes
  double rms_m = 0;       ///< rms_w, 0 without planes
  bool gated = false;
  std::string status;  ///< why gated
};

class QualityGate {
 public:
  explicit QualityGate(const GateOptions& options = {}) : o_(options) {}
  /// Evaluates one frame; `planes` is nullopt when the frame has no plane input.
  FrameQuality evaluate(double sharpness, const std::optional<std::vector<PlaneArea>>& planes);

 private:
  static double median(std::deque<double> v);
  GateOptions o_;
  std::deque<double> sharp_hist_, flat_hist_;
};

}  // namespace rgbdflow::wta
