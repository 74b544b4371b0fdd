// The window of keyframe pairs the global scale is estimated over (section 3.4.2 of
// the enhanced-mapping method). Ratios (eq. 3) are drawn within each pair, whose depth
// points share one camera frame, so the scale needs no depth trajectory; the depth
// points are then placed by the scaled SFM pose of their ref keyframe in the chain's
// metric frame ("sfm_metric": the colour camera of its first keyframe, metres).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/scale/pauta.hpp"
#include "rgbdflow/types/sfm.hpp"

namespace rgbdflow::mapping {

struct ScaleWindowOptions {
  int window = 0;  ///< keyframe pairs accumulated (0 = the whole SFM chain)
};

struct ScaleWindowResult {
  ScaleEstimate scale;   ///< over the window
  TiePoints tie_points;  ///< the window's points: sfm in the chain's SFM frame, depth in "sfm_metric"
};

class ScaleWindow {
 public:
  ScaleWindow(const ScaleWindowOptions& window, const PautaOptions& pauta) : window_(window), pauta_(pauta) {}

  /// Depth-to-colour extrinsics of the frames (identity until set).
  void set_T_color_depth(const Eigen::Isometry3d& T) { T_color_depth_ = T; }

  /// Adds one keyframe pair's tie points (depth: camera frame of ref_seq) and estimates
  /// over the window. A new SFM chain (sfm_frame changes) starts a new window. nullopt,
  /// with `why` set, when the pair's ref keyframe has no SFM pose in the chain.
  [[nodiscard]] std::optional<ScaleWindowResult> add(const TiePoints& ties, std::string* why = nullptr);

  [[nodiscard]] std::size_t pairs() const { return batches_.size(); }
  [[nodiscard]] const std::string& chain() const { return chain_; }

 private:
  struct Batch {
    std::vector<Eigen::Vector3d> sfm, depth;  ///< depth: depth camera of the ref keyframe
    Eigen::Isometry3d T_sfm_ref;              ///< colour camera of the ref keyframe, SFM units
  };
  ScaleWindowResult estimate(const TiePoints& ties) const;

  ScaleWindowOptions window_;
  PautaOptions pauta_;
  std::string chain_;
  std::deque<Batch> batches_;
  std::map<std::uint64_t, Eigen::Isometry3d> T_sfm_;  ///< keyframe seq -> colour camera in the SFM frame
  Eigen::Isometry3d T_color_depth_ = Eigen::Isometry3d::Identity();
};

}  // namespace rgbdflow::mapping
