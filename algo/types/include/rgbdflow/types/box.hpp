// Box dimensioning payload: one measurement event of the box_measure node (a box
// measured, or a counted bad-input status), written by box_log, publishable as
// schemas/msgs/BoxMeasurement.idl once the dds plugin has a converter for it.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow {

/// What became of one object on the platform (or of the platform itself).
enum class BoxStatus {
  kOk,               ///< measured; dims_mm are valid
  kNoPlatform,       ///< no dominant plane in the learning frames: nothing can be measured
  kTouchingBorder,   ///< the still object touches the depth image border (partly out of view)
  kMultipleObjects,  ///< more than one object on the platform at once
  kNotABox,          ///< top not planar / not parallel to the platform, or footprint not rectangular
  kNotStationary,    ///< the object left before it was still for the set time
};

inline const char* box_status_name(BoxStatus s) {
  static constexpr const char* kNames[] = {
      "ok",        "no_platform",   "touching_border", "multiple_objects",
      "not_a_box", "not_stationary"};  // by enumerator
  return kNames[static_cast<int>(s)];
}

/// One event of the dimensioner. Only status kOk carries dimensions; every other
/// status has zero dims (never a number that could be mistaken for a measurement).
struct BoxMeasurement {
  BoxStatus status = BoxStatus::kOk;
  std::string status_name = "ok";  ///< box_status_name(status)
  std::string detail;              ///< why, in words (e.g. "2 objects", "fill 0.62")
  int object_index = 0;            ///< objects seen on the platform so far, 0-based
  std::uint64_t seq = 0;           ///< frame seq the measurement was made at
  double stamp_s = 0;              ///< its stamp [s]
  Eigen::Vector3d dims_mm =
      Eigen::Vector3d::Zero();  ///< length >= width, height [mm] (colour-refined if colour_refined)
  Eigen::Vector3d sigma_mm = Eigen::Vector3d::Zero();             ///< 1-sigma uncertainty of dims_mm [mm]
  Eigen::Vector3d depth_only_dims_mm = Eigen::Vector3d::Zero();   ///< from depth alone [mm]
  Eigen::Vector3d depth_only_sigma_mm = Eigen::Vector3d::Zero();  ///< [mm]
  bool colour_refined = false;  ///< edges refined in the colour image (else dims = depth-only)
  Eigen::Isometry3d T_camera_box =
      Eigen::Isometry3d::Identity();  ///< top-face centre, x along length, z up [m]
  int frames_averaged = 0;            ///< still depth frames averaged for the measurement
  double top_rms_mm = 0;              ///< RMS of the top-plane fit [mm]

  [[nodiscard]] bool valid() const { return status == BoxStatus::kOk; }
};

}  // namespace rgbdflow
