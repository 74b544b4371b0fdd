// The axial depth noise of a structured-light (Kinect v1 class) sensor, Nguyen, Izadi &
// Lovell 2012: sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 [m], z the depth [m]. The
// synthetic scenes render this noise by default (synthetic/render.hpp), fusion weights
// depth by it (tsdf_volume.hpp) and ICP can (IcpOptions::noise_weighting).
#pragma once

namespace rgbdflow {

inline constexpr double kStructuredLightC0_m = 0.0012;  ///< sigma at z0 [m]
inline constexpr double kStructuredLightC2 = 0.0019;    ///< growth with (z - z0)^2 [1/m]
inline constexpr double kStructuredLightZ0_m = 0.4;     ///< [m]

template <class T>
constexpr T structured_light_sigma_m(T z_m) {
  const T d = z_m - T(kStructuredLightZ0_m);
  return T(kStructuredLightC0_m) + T(kStructuredLightC2) * d * d;
}

}  // namespace rgbdflow
