// Plane payloads of the winner-take-all method: planes extracted from one depth
// frame (planes node), their quality (wta_scorer), plane odometry input, plane
// boundaries refined in the colour image (plane_boundary) and the global WTA map of
// planes (wta_scorer). Plane convention everywhere: n . p + d = 0, |n| = 1, n points
// towards the camera that observed it (d > 0 for a plane in front of the camera).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow {

/// One plane of one depth frame, in the depth camera frame.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, towards the camera
  double d = 0;                                        ///< n . p + d = 0 [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< of the inliers [m]
  int label = 0;                                       ///< value in Planes::labels (index + 1)
  std::int64_t inliers = 0;                            ///< pixels assigned to the plane
  double area_m2 = 0;                                  ///< sum of the pixel footprints on the plane [m^2]
  double rms_m = 0;                                    ///< RMS point-to-plane distance of the inliers [m]
  std::vector<Eigen::Vector3f> samples;                ///< a regular subsample of the inliers [m]
};

/// The planes of one depth frame.
struct Planes {
  std::vector<Plane> planes;  ///< sorted by inliers, largest first
  cv::Mat labels;             ///< CV_16UC1, depth image size: 0 = no plane, k = planes[k - 1]
  PinholeCamera camera;       ///< the depth camera
  int sample_stride_px = 4;   ///< Plane::samples: every n-th pixel in both directions
  double stamp_s = 0;
  std::uint64_t index = 0;  ///< frame index
};

/// Quality of one plane (wta_scorer): flatness = area / depth error.
struct PlaneQuality {
  int label = 0;          ///< Plane::label in the frame's Planes
  double area_m2 = 0;     ///< [m^2]
  double rms_m = 0;       ///< [m]
  double flatness = 0;    ///< area_m2 / rms_m [m]
  int map_plane = -1;     ///< matched plane of the global map, -1 none
  double overlap_m2 = 0;  ///< overlap with that map plane [m^2]
  double map_rms_m = 0;   ///< RMS distance of this plane's samples to the map plane [m]
  double fitness = 0;     ///< overlap_m2 / map_rms_m [m]
  bool won = false;       ///< replaced the map plane (higher flatness) or was added
};

/// Per-plane quality records of one frame.
struct PlaneQualities {
  std::vector<PlaneQuality> planes;
  std::uint64_t index = 0;
};

/// A plane of the global winner-take-all map, in the world frame.
struct MapPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit
  double d = 0;                                       ///< n . p + d = 0 [m]
  double flatness = 0;                                ///< of the observation that won [m]
  double rms_m = 0;                                   ///< of that observation [m]
  std::uint64_t source_index = 0;                     ///< frame the winning observation came from
  int observations = 0;                               ///< frames matched to this plane
  double area_m2 = 0;                                 ///< occupied cells * cell area [m^2]
  std::vector<Eigen::Vector3f> cells;                 ///< occupied cell centres on the plane [m]
};

struct PlaneMap {
  std::vector<MapPlane> planes;
  double cell_m = 0.05;  ///< side of the occupancy cells on each plane [m]
  std::uint64_t revision = 0;
};

/// One plane's boundary refined in the colour image (plane_boundary).
struct PlaneBoundary {
  int label = 0;                          ///< Plane::label
  std::vector<Eigen::Vector2d> depth_px;  ///< polygon traced on the depth label image [px]
  std::vector<Eigen::Vector2d> color_px;  ///< refined polygon in the colour image [px]
  std::vector<Eigen::Vector3d> points;    ///< refined polygon lifted onto the plane, depth frame [m]
  std::vector<bool> edge_matched;         ///< per polygon edge i -> i+1: matched to a colour segment
};

struct PlaneBoundaries {
  std::vector<PlaneBoundary> boundaries;
  std::uint64_t index = 0;
};

}  // namespace rgbdflow
