// Winner-take-all scoring of a stream of frames (what the wta_scorer node runs):
// spectral sharpness of the colour image, the flatness terms and the gate of
// QualityGate, and, for frames with a pose that pass the gate, the frame's planes
// inserted into the global WTA plane map:
//   per plane    fitness_i = overlap_i / map_rms_i (WtaPlaneMap::insert)
//   per frame    fitness = sum_i overlap_i / sqrt(sum_i overlap_i map_rms_i^2 / sum_i overlap_i),
//                the frame as a local map: overlap area / overlap-weighted RMS error.
#pragma once

#include <cstdint>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/planes/wta_plane_map.hpp"
#include "rgbdflow/quality/frame_quality.hpp"
#include "rgbdflow/quality/sharpness.hpp"
#include "rgbdflow/types/cloud.hpp"
#include "rgbdflow/types/planes.hpp"
#include "rgbdflow/types/quality.hpp"

namespace rgbdflow::wta {

/// The quality records of one frame.
struct ScoredFrame {
  Quality quality;        ///< score, sharpness, flatness, fitness, gated
  PlaneQualities planes;  ///< one record per plane of the frame (empty without planes)
};

class WtaScorer {
 public:
  explicit WtaScorer(const SharpnessOptions& sharpness = {}, const GateOptions& gate = {},
                     const planes::WtaMapOptions& map = {});
  /// Scores frame `index`. `planes` (may be null): its planes; `T_world_camera` (may
  /// be null: no valid pose): its pose, which makes an ungated frame's planes part of
  /// the map.
  ScoredFrame score(const cv::Mat& color, const Planes* planes, const Eigen::Isometry3d* T_world_camera,
                    std::uint64_t index);
  /// Frames inserted into the map so far (PlaneMap::revision).
  [[nodiscard]] std::uint64_t revision() const { return map_frames_; }
  [[nodiscard]] const planes::WtaPlaneMap& plane_map() const { return map_; }
  /// The map as the PlaneMap type (occupied cell centres of every plane).
  [[nodiscard]] PlaneMap map() const;
  /// The map's occupied cells with the plane normals, one colour per plane.
  [[nodiscard]] PointCloud map_cloud() const;

 private:
  SharpnessOptions sharp_;
  QualityGate gate_;
  planes::WtaPlaneMap map_;
  std::uint64_t map_frames_ = 0;
};

}  // namespace rgbdflow::wta
