// Dense depth from colour (dense_stereo -> vdb_fusion): one keyframe's depth map from
// multi-view stereo with its per-pixel uncertainty and confidence.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow {

/// Depth of one reference keyframe from colour, in that keyframe's colour camera at the
/// matching resolution (`camera`). Pixels without a trusted depth hold 0 in `depth`.
struct StereoDepth {
  cv::Mat depth;       ///< CV_32FC1 [m] along the camera z axis, 0 = no depth
  cv::Mat sigma_m;     ///< CV_32FC1 first-order depth standard deviation [m], 0 where no depth
  cv::Mat confidence;  ///< CV_32FC1 in [0, 1]; 0 where no depth (untextured, ambiguous, occluded)
  cv::Mat color;       ///< CV_8UC3 BGR at the depth resolution (for the colour grid)
  PinholeCamera camera;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< this colour camera -> world
  std::uint64_t ref_seq = 0;                                         ///< the keyframe the depth belongs to
  std::uint64_t src_seq = 0;                                         ///< the keyframe it was matched against
  double baseline_m = 0;  ///< |camera centre distance| of the pair [m]
  bool refined = false;   ///< the pair's relative pose was refined from its images (stereo::PairRefiner)
  int refine_inliers = 0;
  double refine_rotation_deg = 0;   ///< how far the refinement turned the relative rotation [deg]
  double refine_direction_deg = 0;  ///< ... and the baseline direction [deg]
};

}  // namespace rgbdflow
