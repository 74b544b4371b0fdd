// Plane boundaries refined in the colour image. Each plane's region of the depth
// label image is traced (largest outer contour, cv::approxPolyDP), its vertices are
// lifted onto the plane (viewing ray of the depth pixel intersected with the plane),
// moved into the colour camera through T_color_depth and projected with the colour
// intrinsics. Every polygon edge is matched to the colour line segments
// (cv::LineSegmentDetector) that run parallel to it (max_angle_deg) within
// max_dist_px; the matched segments' points give the refined edge line (total least
// squares, weighted by length); consecutive refined lines intersect in the refined
// vertices, which are lifted back to 3-D by intersecting the colour viewing ray with
// the plane:  X_c = (-d_c / (n_c . r)) r,  r = K_c^-1 (u, v, 1),  n_c = R n,
// d_c = d - n_c . t  for  T_color_depth = [R | t].
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/planes.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::boundary {

struct BoundaryOptions {
  double approx_eps_px = 2.0;        ///< polygon approximation tolerance on the depth image [px]
  int min_region_px = 400;           ///< smaller plane regions are not traced [depth px]
  double min_edge_px = 15;           ///< shorter colour edges are not matched [colour px]
  double max_angle_deg = 4.0;        ///< segment vs edge direction
  double max_dist_px = 8.0;          ///< segment end points to the edge line [colour px]
  double min_segment_px = 10;        ///< shorter colour segments are ignored [colour px]
  double line_tolerance_px = 1.5;    ///< segments within this offset of the best-supported one form the edge
  double min_corner_angle_deg = 15;  ///< consecutive edges closer to parallel keep their vertex
};

struct PlaneInput {
  int label = 0;  ///< value in the label image
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0;
};

struct Boundary {
  int label = 0;
  std::vector<Eigen::Vector2d> depth_px;      ///< traced polygon [depth px]
  std::vector<Eigen::Vector2d> raw_color_px;  ///< its projection into the colour image
  std::vector<Eigen::Vector2d> color_px;      ///< refined polygon [colour px]
  std::vector<Eigen::Vector3d> raw_points;    ///< traced polygon on the plane, depth frame [m]
  std::vector<Eigen::Vector3d> points;        ///< refined polygon on the plane, depth frame [m]
  std::vector<bool> edge_matched;             ///< edge i -> i + 1 matched to colour segments
};

struct BoundaryResult {
  std::vector<Boundary> boundaries;
  int segments = 0;  ///< colour line segments detected
  int edges = 0, edges_matched = 0;
};

/// Colour line segments (x1, y1, x2, y2) of a BGR or grey image (LSD).
std::vector<cv::Vec4f> detect_segments(const cv::Mat& color);

BoundaryResult refine_boundaries(const cv::Mat& labels, const std::vector<PlaneInput>& planes,
                                 const PinholeCamera& depth_camera, const std::vector<cv::Vec4f>& segments,
                                 const PinholeCamera& color_camera, const Eigen::Isometry3d& T_color_depth,
                                 const BoundaryOptions& options = {});

/// The boundaries of one frame's planes (what the plane_boundary node emits): LSD on
/// the frame's colour image, then refine_boundaries with the frame's calibration.
PlaneBoundaries frame_boundaries(const RgbdFrame& frame, const Planes& planes,
                                 const BoundaryOptions& options);

}  // namespace rgbdflow::boundary
