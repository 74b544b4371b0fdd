// The SFM chain of the triangulation stage (section 3.3 of the enhanced-mapping
// method): each keyframe pair's inlier tie points intersected in the SFM frame, linked
// into a chain of pairs by the median depth ratio of common tracks (one scale per
// chain), re-intersected from every keyframe of a track, gated by their predicted
// range error, and paired with their depth points (eq. 1). README.md has the frames.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/sfm/depth_lookup.hpp"
#include "rgbdflow/sfm/triangulation.hpp"
#include "rgbdflow/types/cloud.hpp"
#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/pose.hpp"
#include "rgbdflow/types/sfm.hpp"

namespace rgbdflow::colour {

struct SfmChainOptions {
  enum class Frame { kChained, kPair };
  /// kChained: one SFM frame per chain of linked pairs ("sfm/<first keyframe>");
  /// kPair: every pair its own frame (ref colour camera, unit baseline).
  Frame sfm_frame = Frame::kChained;
  int min_common_tracks = 15;      ///< tracks needed to link a pair into the chain
  int track_views = 6;             ///< keyframes a tracked tie point is intersected from (2: two-view)
  double max_range_sigma = 0.012;  ///< drop tie points whose range sigma per px exceeds this share (0 = off)
  double min_tie_share = 0.3;      ///< ... but keep at least this share of the pair's tie points
  double keypoint_offset_px = 0.25;  ///< subtracted from keypoint x and y (OpenCV 4.6 SIFT bias) [px]
};

/// What one keyframe pair gives.
struct SfmPair {
  TiePoints tie_points;  ///< sfm + depth pairs, sfm_only, T_sfm_cur
  PointCloud cloud;      ///< the pair's SFM points (frame = sfm_frame), coloured from the ref image
  std::string warning;   ///< set when the pair could not be linked and a new chain started
};

class SfmChain {
 public:
  SfmChain(const SfmChainOptions& options, const TriangulationOptions& triangulation,
           const DepthLookupOptions& depth);

  /// Adds the keyframe pair (`inliers`, `pose`: five_point's outputs of one frame).
  /// nullopt when they are not a valid keyframe pair (nothing to triangulate).
  [[nodiscard]] std::optional<SfmPair> add(const Matches& inliers, const RelativePose& pose);

  /// Name of the current chain's SFM frame ("sfm/<seq of its first keyframe>").
  [[nodiscard]] std::string frame_name() const { return "sfm/" + std::to_string(anchor_seq_); }
  /// Tracks that can continue into the next pair (seen in the last pair's cur keyframe).
  [[nodiscard]] std::size_t live_tracks() const { return tracks_.size(); }

 private:
  SfmChainOptions o_;
  TriangulationOptions tri_;
  DepthLookupOptions depth_;
  bool have_prev_ = false;
  std::uint64_t prev_cur_seq_ = 0, anchor_seq_ = 0;
  Eigen::Isometry3d T_sfm_prev_cur_ = Eigen::Isometry3d::Identity();
  std::unordered_map<int, double> prev_z_cur_;  ///< cur keypoint -> depth along cur axis, SFM units
  int next_track_ = 0;
  std::unordered_map<int, std::vector<std::pair<std::uint64_t, Eigen::Vector2d>>>
      tracks_;                                               ///< (keyframe, px)
  std::unordered_map<int, int> track_of_cur_;                ///< previous pair's cur keypoint -> track
  std::map<std::uint64_t, Eigen::Isometry3d> kf_T_cam_sfm_;  ///< chain keyframe -> T_colour_sfm
};

}  // namespace rgbdflow::colour
