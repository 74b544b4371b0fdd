// Plane extraction from an organised depth image by agglomerative hierarchical
// clustering (AHC; Feng, Taguchi & Kamat, "Fast Plane Extraction in Organized Point
// Clouds Using Agglomerative Hierarchical Clustering", ICRA 2014), then a RANSAC +
// least-squares refinement per plane:
//   1. block graph: the image is cut into block_px x block_px cells; a cell is a node
//      when it has no missing depth, no depth discontinuity between neighbouring
//      pixels (|z_a - z_b| > jump_c0 + jump_c2 z^2) and its plane fit passes
//      RMS < T(z) = rms_c0 + rms_c2 z^2 (the paper's T_MSE = (sigma z^2 + eps)^2);
//      4-connected cells are edges;
//   2. AHC: pop the node of least MSE from a min-heap, merge it with the neighbour
//      whose union fits best; if even that union fails T, the node is a plane when it
//      has at least min_blocks cells (and is dropped from the graph either way);
//   3. pixel refinement: every pixel of a cell next to (or in) a plane's cells goes to
//      the adjacent plane of least point-to-plane distance within refine_k T(z);
//   4. per plane: least squares on those pixels, RANSAC over a subsample (kept when
//      it has ransac_margin more inliers), robust residual scale sigma = 1.4826 MAD, pixels
//      re-assigned to the refined planes within max(min_inlier_m, 3 sigma) (scaled
//      with T(z), capped at refine_k T(z)), final least-squares fit.
// Plain OpenCV core + Eigen.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/planes.hpp"
#include "rgbdflow/types/rgbd.hpp"

namespace rgbdflow::planes {

struct ExtractOptions {
  int block_px = 10;         ///< cell side [px]
  double depth_min_m = 0.1;  ///< depth outside [min, max] is missing [m]
  double depth_max_m = 4.0;
  double rms_c0_m = 0.004;         ///< plane RMS threshold T(z) = c0 + c2 z^2 [m]
  double rms_c2 = 0.0016;          ///< [1/m]
  double jump_c0_m = 0.02;         ///< neighbouring-pixel depth discontinuity c0 + c2 z^2 [m]
  double jump_c2 = 0.01;           ///< [1/m]
  double max_missing_share = 0;    ///< a cell with more missing pixels is rejected, [0, 1)
  int min_blocks = 8;              ///< cells a plane needs
  std::int64_t min_inliers = 800;  ///< pixels a plane needs after refinement
  double refine_k = 2.5;           ///< pixel inlier distance = refine_k T(z) ...
  double min_inlier_m = 0.001;  ///< ... tightened to max(min_inlier_m, 3 sigma_robust) in the final pass [m]
  int refine_passes = 1;        ///< fit + robust scale + re-assignment rounds
  int ransac_iterations = 30;   ///< per plane; 0: least squares only
  int ransac_samples = 1000;    ///< subsample scored by RANSAC
  double ransac_margin = 0.05;  ///< a hypothesis needs this share more inliers than least squares
  int sample_stride_px = 4;     ///< ExtractedPlane::samples: every n-th pixel
  std::uint64_t seed = 1;       ///< RANSAC sampling
};

struct ExtractedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, towards the camera
  double d = 0;                                       ///< n . p + d = 0 [m]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::int64_t inliers = 0;
  double area_m2 = 0;
  double rms_m = 0;
  int blocks = 0;  ///< cells of the AHC cluster
  std::vector<Eigen::Vector3f> samples;
};

struct ExtractResult {
  std::vector<ExtractedPlane> planes;  ///< largest first
  cv::Mat labels;                      ///< CV_16UC1: 0 none, k = planes[k - 1]
  int blocks_total = 0;
  int blocks_planar = 0;  ///< cells that passed the tests
  int merges = 0;
  double ms_blocks = 0, ms_ahc = 0, ms_refine = 0;  ///< stage times [ms]
  std::string status;                               ///< "" or why no plane, e.g. "no valid depth"
};

/// Extracts planes from a CV_32FC1 depth image [m] (0 / NaN missing) of `camera`.
ExtractResult extract_planes(const cv::Mat& depth, const PinholeCamera& camera,
                             const ExtractOptions& options);

/// The planes of one frame's depth image as the Planes type (what the planes node
/// emits): planes[k].label = k + 1 in the label image, the depth camera, the frame's
/// stamp and index. `status` (may be null) gets ExtractResult::status.
Planes frame_planes(const RgbdFrame& frame, const ExtractOptions& options, std::string* status = nullptr);

}  // namespace rgbdflow::planes
