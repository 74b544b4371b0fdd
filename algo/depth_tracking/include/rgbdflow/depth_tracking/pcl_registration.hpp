// PCL registration on voxel-downsampled clouds from the depth pyramid: GICP (the icp
// node's `method: gicp`) and point-to-plane ICP with normals (benchmark peer).
// PCL headers stay inside pcl_registration.cpp.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::mapping {

struct PclRegistrationOptions {
  enum class Method { kGicp, kPointToPlane };
  Method method = Method::kGicp;
  double voxel_m = 0.03;              ///< voxel size of the downsampling [m]
  double max_correspondence_m = 0.1;  ///< correspondence gate [m]
  int max_iterations = 30;
  double transformation_epsilon = 1e-6;
  /// Replace the FLANN kd-tree by a plain single-threaded one: Debian's FLANN opens an
  /// OpenMP region per query, ~10x overhead (measured in docs/benchmarks.md). false = stock PCL.
  bool fast_search = true;
};

struct PclRegistrationResult {
  bool valid = false;
  std::string status;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;  ///< PCL's flag (true even when the iteration limit was hit)
  double fitness = 0;      ///< PCL fitness score (mean squared distance) [m^2]
  int source_points = 0;   ///< after downsampling
  int target_points = 0;
};

/// Points (and normals: needed for kPointToPlane; may be empty for GICP) of one cloud.
struct CloudView {
  const std::vector<Eigen::Vector3f>* points = nullptr;   ///< NaN entries are skipped
  const std::vector<Eigen::Vector3f>* normals = nullptr;  ///< same size or null
};

PclRegistrationResult pcl_register(const CloudView& source, const CloudView& target,
                                   const Eigen::Isometry3d& T_target_source_guess,
                                   const PclRegistrationOptions& options);

}  // namespace rgbdflow::mapping
