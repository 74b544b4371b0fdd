// Box dimensioning on a static platform (algorithm layer, no graph/ include):
// learn the empty platform plane, wait until one object is still, segment it above
// the platform, fit the top plane and the minimum-area footprint rectangle, refine
// the four top edges in the (higher-resolution) colour image and lift them back onto
// the top plane. Data problems come back as a Status, never as a wrong number.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/box.hpp"
#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::box {

/// n . p + d = 0, |n| = 1, n towards the camera (d > 0).
struct PlaneFit {
  bool ok = false;
  Eigen::Vector3d n = -Eigen::Vector3d::UnitZ();
  double d = 0;
  double inlier_share = 0;  ///< of the valid pixels
  double rms_m = 0;
  std::int64_t inliers = 0;
};

enum class Status {
  kLearning,         ///< still collecting empty-platform frames
  kEmpty,            ///< platform learnt, nothing on it
  kWaiting,          ///< object present, moving or not yet still for long enough
  kMeasured,         ///< this object was measured (or rejected); waiting for it to leave
  kOk,               ///< event: measured
  kNoPlatform,       ///< event: learning frames hold no dominant plane
  kTouchingBorder,   ///< event: still object touches the image border
  kMultipleObjects,  ///< event: several objects at once
  kNotABox,          ///< event: top not planar / footprint not rectangular
  kNotStationary,    ///< event: object left before it was still long enough
};
const char* status_name(Status s);

struct Options {
  int background_frames = 5;          ///< empty-platform frames averaged to learn the platform
  double min_platform_share = 0.5;    ///< platform plane inliers / image pixels needed
  double plane_tolerance_m = 0.004;   ///< platform RANSAC inlier band [m] (plus 3 sigma(z))
  double height_threshold_m = 0.01;   ///< object pixels are this far above the platform [m]
  int min_object_px = 400;            ///< smaller blobs are noise [depth px]
  int border_margin_px = 2;           ///< an object this close to the image edge touches it [px]
  double still_time_s = 0.5;          ///< object must be still this long before it is measured [s]
  double still_mask_change = 0.03;    ///< share of object pixels that may change between frames
  double still_depth_m = 0.002;       ///< median |depth change| allowed on the object [m]
  int max_average_frames = 16;        ///< still frames averaged for the measurement
  double noise_c0_m = 0.0001;         ///< depth noise model sigma(z) = c0 + c2 z^2 [m] (uncertainties)
  double noise_c2 = 0.0025;           ///< [1/m]
  double top_tilt_deg = 5;            ///< top plane may tilt this much against the platform [deg]
  double min_fill = 0.85;             ///< top points / top rectangle area (rectangularity)
  double max_outside_share = 0.1;     ///< object points outside the top's footprint (+ margin)
  double max_top_rms_factor = 4;      ///< top RMS may be this many sigma(z) (planarity)
  double depth_edge_sys_px = 0.5;     ///< systematic depth edge uncertainty per side [depth px]
  bool refine_colour = true;          ///< refine the top edges in the colour image
  double edge_search_px = 0;          ///< colour search half-width [px]; 0: from the depth pixel size
  double max_colour_shift_sigma = 5;  ///< colour-refined dims may differ from depth-only by this many sigma
};

/// One object measurement (or rejection) of a box.
struct Measurement {
  Status status = Status::kOk;
  std::string detail;
  int object_index = 0;
  std::uint64_t seq = 0;
  double stamp_s = 0;
  Eigen::Vector3d dims_m = Eigen::Vector3d::Zero();  ///< length >= width, height [m]
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d depth_dims_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d depth_sigma_m = Eigen::Vector3d::Zero();
  bool colour_refined = false;
  Eigen::Isometry3d T_camera_box = Eigen::Isometry3d::Identity();  ///< top-face centre in the depth camera
  int frames_averaged = 0;
  double top_rms_m = 0;
  double fill = 0;           ///< top points / rectangle area
  double outside_share = 0;  ///< object points outside the top's footprint
  double edge_rms_px = 0;    ///< mean RMS of the colour edge-line fits [colour px]
};

/// Robust plane fit (RANSAC + least squares) of every valid depth pixel (0 = missing).
PlaneFit fit_platform(const cv::Mat& depth, const PinholeCamera& cam, const Options& o);

/// Measures the single object above `platform` in an (averaged) depth image plus a
/// colour image (may be empty: depth only). Status kOk, kTouchingBorder,
/// kMultipleObjects or kNotABox; dims only with kOk.
Measurement measure_box(const cv::Mat& depth, const cv::Mat& color, const PinholeCamera& depth_cam,
                        const PinholeCamera& color_cam, const Eigen::Isometry3d& T_color_depth,
                        const PlaneFit& platform, const Options& o);

/// Object pixels (CV_8U 0/255): above the platform by height_threshold_m, opened, and
/// blobs smaller than min_object_px removed. `blobs` gets the number of blobs.
cv::Mat object_mask(const cv::Mat& depth, const PinholeCamera& cam, const PlaneFit& platform,
                    const Options& o, int* blobs = nullptr);

/// The production-line state machine: frame by frame, emits at most one event.
class BoxMeasurer {
 public:
  explicit BoxMeasurer(Options o) : o_(std::move(o)) {}

  struct Frame {
    cv::Mat depth;  ///< CV_32F [m], 0 = missing
    cv::Mat color;  ///< CV_8UC3 (may be empty)
    PinholeCamera depth_cam, color_cam;
    Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
    std::uint64_t seq = 0;
    double stamp_s = 0;
  };
  /// Returns an event (kOk or a bad-input status) or nothing; state() tells where it is.
  std::optional<Measurement> step(const Frame& f);
  /// The same for frame `seq` of an RGB-D stream.
  std::optional<Measurement> step(const RgbdFrame& f, std::uint64_t seq);
  [[nodiscard]] Status state() const { return state_; }
  [[nodiscard]] const PlaneFit& platform() const { return platform_; }
  [[nodiscard]] int objects_seen() const { return objects_; }

 private:
  void reset_object();
  Options o_;
  Status state_ = Status::kLearning;
  PlaneFit platform_;
  cv::Mat bg_sum_, bg_count_;
  int bg_frames_ = 0;
  cv::Mat prev_mask_, prev_depth_;
  bool object_present_ = false;
  double still_since_s_ = -1;
  double prev_stamp_s_ = 0;
  cv::Mat avg_sum_, avg_count_;
  int avg_frames_ = 0;
  int objects_ = 0;
};

/// The event status of the BoxMeasurement type (the states kLearning .. kMeasured are
/// never events; they map to kOk).
BoxStatus box_status(Status s);
/// An event as the BoxMeasurement type: millimetres, and zero dimensions for every
/// status but kOk.
BoxMeasurement to_box_measurement(const Measurement& m);

}  // namespace rgbdflow::box
