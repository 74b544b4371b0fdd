// Rigid motion between two sets of paired 3D points with outliers: seeded 3-point
// RANSAC, Horn's closed form (eq. 6, rigid_svd) per sample and on the inliers. The
// samples depend only on the seed, so a run gives the same motion on any thread count.
// Used by loop-closure verification and by the metric feature motion of each frame
// against its keyframe (matched keypoints with depth at both ends).
//
//   RigidRansacOptions o;  o.inlier_m = 0.03;  o.seed = seed ^ frame_seq;
//   const RigidRansacResult r = rigid_ransac(cur_points, ref_points, o);   // r.T maps cur onto ref
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::mapping {

struct RigidRansacOptions {
  double inlier_m = 0.03;  ///< |T a_i - b_i| below this is an inlier [m]
  int iterations = 300;    ///< samples drawn (degenerate ones are skipped, not redrawn)
  int refits = 2;          ///< Horn on the inliers, then the inliers again, this many times
  std::uint64_t seed = 1;  ///< of the sample sequence
};

struct RigidRansacResult {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< maps a onto b
  std::vector<int> inliers;                             ///< of T after the refits
  bool found = false;                                   ///< some sample was solved
};

/// Pairs i with |T a_i - b_i| < thr, and their summed squared error in `cost` (optional).
std::vector<int> rigid_inliers(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& a,
                               const std::vector<Eigen::Vector3d>& b, double thr, double* cost = nullptr);

/// The motion taking a onto b supported by the most pairs (ties: the lower summed error).
/// A sample is solved only when its pairwise distances agree within 2 inlier_m in both
/// sets and its triangle is not thinner than 2 inlier_m over its longest side.
RigidRansacResult rigid_ransac(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                               const RigidRansacOptions& options);

}  // namespace rgbdflow::mapping
