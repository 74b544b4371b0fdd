// Ground truth emitted by the synthetic_rgbd source next to each frame: the random
// colour effects applied to it and, for the boxes scene, the boxes on the platform.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow {

/// One box of the production line at one frame.
struct BoxTruth {
  int id = 0;                    ///< index of the placement cycle in the sequence
  int part = 0;                  ///< 0, or 1 for the second box of a pair
  std::string event = "single";  ///< single | pair | border | non_box (what this cycle places)
  bool is_box = true;            ///< false: not a cuboid (size / pose are its bounding box)
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< length >= width (box x, y), height (z) [m]
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();  ///< box centre, z up
  bool stationary = false;     ///< held still on the platform in this frame
  bool fully_visible = false;  ///< all 8 corners inside the depth image (and in front of it)
};

/// Per-frame truth of a synthetic frame (same seq and stamp as the frame).
struct SyntheticTruth {
  std::uint64_t index = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< depth camera -> world
  bool blurred = false;                                              ///< colour motion blur applied
  double blur_px = 0;                                                ///< its length [px]
  double noise_scale = 1;         ///< depth noise sigma multiplier applied (noisy_share frames)
  bool exposure_changed = false;  ///< exposure / colour deviation applied
  Eigen::Vector3d gain_bgr = Eigen::Vector3d::Ones();  ///< per-channel colour gain applied
  std::vector<BoxTruth> boxes;                         ///< boxes scene: boxes present (empty platform: none)
  Eigen::Vector4d platform_plane = Eigen::Vector4d::Zero();  ///< boxes: n.p + d = 0, world, n up
};

}  // namespace rgbdflow
