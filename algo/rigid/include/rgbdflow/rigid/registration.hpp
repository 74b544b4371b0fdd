// Registration of one window of tie points with its global scale (section 3.4.3 of
// the enhanced-mapping method), and the report of a run's last registration in the
// layout of the paper's Table 2 (JSON + Markdown).
#pragma once

#include <cstddef>
#include <string>

#include "rgbdflow/rigid/besl.hpp"
#include "rgbdflow/types/report.hpp"
#include "rgbdflow/types/sfm.hpp"

namespace rgbdflow::mapping {

/// One registration with what its report shows.
struct RegistrationRecord {
  Registration registration;  ///< T_depth_sfm, scale and the per-iteration rows
  ScaleEstimate scale;        ///< the scale it was computed with
  std::size_t pairs = 0;      ///< tie points registered
  std::string sfm_frame;
  double final_rms_m = 0;  ///< RMS residual of the final inliers [m]
  int final_points = 0;    ///< final inliers
};

/// Scales ties.sfm by `scale` (per axis when scale.per_axis, eq. 5) and registers it
/// onto ties.depth (eqs. 6-7); an invalid scale gives an invalid registration.
[[nodiscard]] RegistrationRecord register_tie_points(const TiePoints& ties, const ScaleEstimate& scale,
                                                     const BeslOptions& options);

/// The report named `name` of `last` (nullptr: no tie points reached the registration).
[[nodiscard]] Report registration_report(const std::string& name, const RegistrationRecord* last);

}  // namespace rgbdflow::mapping
