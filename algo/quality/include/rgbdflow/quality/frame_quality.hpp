// Per-frame winner-take-all quality: combines the spectral sharpness of the colour
// image with the flatness of the frame's planes (area / depth error) and gates frames
// under absolute or relative thresholds.
//   depth error     e_i = rms_i (z_ref / z_i)^2: plane i's RMS referred to the depth
//                   z_ref (error_ref_depth_m; 0: raw RMS), z_i its centroid depth;
//                   e = sum_i A_i e_i / sum_i A_i  [m]
//   frame flatness  F = sum_i A_i / e  [m^2 / m]; 0 when the frame has a plane input but no plane
//   score           s = sharpness / e   (sharpness alone without a plane input; 0 with no plane)
//   gated           sharpness < min_sharpness, or < min_sharpness_ratio * median of the
//                   previous `history` frames' sharpness, or likewise for F.
// Why the depth reference: depth noise grows ~z^2, so the raw area-weighted RMS is
// dominated by which planes a frame sees. On a noisy frame the far planes are lost
// first (their cells fail the plane test), the near ones that survive have small RMS,
// and the raw error barely rises (synthetic room, depth sigma x3: raw RMS x1.25,
// referred error x4.9); only the lost area pulled F down.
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
  double min_error_m = 1e-4;       ///< floor of e [m]
  double error_ref_depth_m = 1.0;  ///< z_ref of the depth error [m]; 0: raw RMS (no depth reference)
};

struct PlaneArea {
  double area_m2 = 0;
  double rms_m = 0;
  double depth_m = 0;  ///< centroid depth z_i [m]; 0: unknown (raw RMS)
};

struct FrameQuality {
  double score = 0;
  double sharpness = 0;
  double flatness_m = 0;  ///< F, 0 without planes
  double rms_m = 0;       ///< e (depth error referred to error_ref_depth_m), 0 without planes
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
