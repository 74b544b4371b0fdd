// Per-frame quality record of the winner-take-all method (wta_scorer -> vdb_fusion).
#pragma once

#include <string>

namespace rgbdflow {

/// Quality of one frame. `score` is what winner-take-all fusion compares (higher is
/// better; only its order matters across frames of one run); the components explain it.
struct Quality {
  double score = 1.0;    ///< combined quality used by vdb_fusion mode `wta`
  double sharpness = 0;  ///< share of the centred, normalised Fourier magnitude above a threshold, [0, 1]
  double flatness = 0;   ///< plane area / plane depth error (referred to 1 m depth) [m^2 / m]; 0: no plane
  double fitness = 0;    ///< overlap area / plane error against the global map [m^2 / m]
  bool gated = false;    ///< under the thresholds: consumers skip this frame
  std::string status;    ///< why gated, or "" when not
};

}  // namespace rgbdflow
