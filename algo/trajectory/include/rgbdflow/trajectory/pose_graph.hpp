// A keyframe pose graph: vertices are camera poses T_world_camera, edges relative poses
// T_from_to with a 6x6 information matrix (rotation first, then translation, in the
// `from` frame), priors absolute poses; solved by Ceres (Levenberg-Marquardt, one
// thread: the result is bit for bit the same for the same input) with a robust loss on
// every edge marked robust. Ceres stays inside pose_graph.cpp.
//
//   PoseGraph g;
//   g.add_vertex(0, T_world_0, /*fixed=*/true);
//   g.add_vertex(10, T_world_10);
//   g.add_edge({0, 10, T_0_10, information, "depth"});
//   const PoseGraphResult r = g.solve({});
//   // g.pose(10)
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rgbdflow::mapping {

using Information6d = Eigen::Matrix<double, 6, 6>;

enum class RobustLoss { kNone, kHuber, kCauchy };
/// "none" / "huber" / "cauchy" with their losses.
std::vector<std::pair<std::string, RobustLoss>> robust_loss_names();

struct PoseGraphOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 3.0;  ///< of the whitened residual (in standard deviations) where the loss turns robust
  int max_iterations = 100;  ///< per solve
  /// Solve without the robust loss first and then with it from that solution (else with
  /// it from the given poses, where an edge repairing a tracking failure looks like an outlier).
  bool warm_start = true;
  /// Variance component estimation (Foerstner): after a least-squares solve, each group
  /// of edges (a kind; its rotation and translation rows apart when its information has
  /// no rotation-translation block) gets the factor sum(r^2) / sum(redundancy) on its
  /// variance from its whitened residuals r and redundancy numbers (1 - the diagonal of
  /// J (J^T J)^-1 J^T: what of each residual the other edges check), and the graph is
  /// solved again with the informations divided by the factors; this many rounds (0: the
  /// informations as given). A group with less than min_redundancy keeps its factor.
  int weight_rounds = 0;
  double min_redundancy = 2.0;
  /// The kinds whose factors are estimated (empty: every kind); the others keep their
  /// informations and are the reference.
  std::vector<std::string> weight_kinds;
};

struct PoseGraphEdge {
  std::uint64_t from = 0, to = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  /// Rotation [1/rad^2] first, then translation [1/m^2]; residual: 2 vec(q_est q_meas^-1)
  /// and t_est - t_meas, both in the `from` frame (left perturbation).
  Information6d information = Information6d::Identity();
  std::string kind;    ///< "depth", "colour", "loop", ... (reported per kind)
  bool robust = true;  ///< under the robust loss (else plain least squares)
};

struct PoseGraphPrior {
  std::uint64_t vertex = 0;
  Eigen::Isometry3d T_world_vertex = Eigen::Isometry3d::Identity();
  Information6d information = Information6d::Identity();  ///< as for edges, in the world frame
  std::string kind = "prior";
  bool robust = true;
};

struct PoseGraphResult {
  bool solved = false;
  std::string status;  ///< Ceres' brief report, or why nothing was solved
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  /// Per edge kind: edges, and edges whose whitened residual after the solve exceeds
  /// loss_scale (down-weighted by the robust loss).
  std::map<std::string, std::pair<int, int>> edges_by_kind;
  /// weight_rounds: per group ("colour rotation", "colour translation", "depth", ...) the
  /// estimated factor on its standard deviations (the square root of the variance factor,
  /// all rounds multiplied) and the group's redundancy in the last round.
  std::map<std::string, std::pair<double, double>> sigma_factors;
};

class PoseGraph {
 public:
  /// A vertex; `fixed` ones are held (at least one fixes the gauge; else the first is).
  void add_vertex(std::uint64_t id, const Eigen::Isometry3d& T_world_vertex, bool fixed = false);
  /// Throws std::invalid_argument when a vertex is unknown or the information is not finite.
  void add_edge(const PoseGraphEdge& edge);
  void add_prior(const PoseGraphPrior& prior);

  /// Solves (when there is any edge or prior); the vertices then hold the result.
  PoseGraphResult solve(const PoseGraphOptions& options);

  [[nodiscard]] bool has_vertex(std::uint64_t id) const { return vertices_.count(id) != 0; }
  [[nodiscard]] Eigen::Isometry3d pose(std::uint64_t id) const;
  [[nodiscard]] std::size_t vertices() const { return vertices_.size(); }
  [[nodiscard]] const std::vector<PoseGraphEdge>& edges() const { return edges_; }

 private:
  struct Vertex {
    Eigen::Quaterniond q;
    Eigen::Vector3d t;
    bool fixed = false;
  };
  std::map<std::uint64_t, Vertex> vertices_;
  std::vector<PoseGraphEdge> edges_;
  std::vector<PoseGraphPrior> priors_;
};

/// The value a chi-square variable with `dof` degrees of freedom exceeds with probability
/// `p` (dof 1: exact; else the Wilson-Hilferty approximation, within 1 % for dof >= 3).
double chi_square_quantile(int dof, double p);

/// The adjoint of T in the left-perturbation, (rotation, translation) convention:
/// T exp(xi) = exp(Ad_T xi) T, Ad_T = [R 0; [t]x R  R].
Eigen::Matrix<double, 6, 6> adjoint(const Eigen::Isometry3d& T);
/// The inverse of a symmetric matrix with its eigenvalues floored at `floor` (> 0).
Eigen::Matrix<double, 6, 6> invert_symmetric(const Eigen::Matrix<double, 6, 6>& m, double floor);

/// The covariance of the composition of independent relative motions, each given by its
/// information in its own `from` frame, expressed in the frame of the first (first-order
/// propagation with the adjoint of the motion so far). Information that is not positive
/// definite is regularised by `floor` on its eigenvalues.
class MotionCovariance {
 public:
  explicit MotionCovariance(double floor = 1e-9) : floor_(floor) {}
  /// Appends T_prev_cur with its information (rotation first, then translation).
  void append(const Eigen::Isometry3d& T_prev_cur, const Information6d& information);
  [[nodiscard]] Information6d information() const;  ///< of the composed motion
  [[nodiscard]] const Eigen::Matrix<double, 6, 6>& covariance() const { return covariance_; }
  [[nodiscard]] const Eigen::Isometry3d& motion() const { return T_; }
  [[nodiscard]] int steps() const { return steps_; }

 private:
  double floor_;
  Eigen::Isometry3d T_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> covariance_ = Eigen::Matrix<double, 6, 6>::Zero();
  int steps_ = 0;
};

}  // namespace rgbdflow::mapping
