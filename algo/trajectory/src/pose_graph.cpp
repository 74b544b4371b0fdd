// Keyframe pose graph solved by Ceres (see pose_graph.hpp).
#include "rgbdflow/trajectory/pose_graph.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <ceres/ceres.h>

namespace rgbdflow::mapping {

std::vector<std::pair<std::string, RobustLoss>> robust_loss_names() {
  return {{"none", RobustLoss::kNone}, {"huber", RobustLoss::kHuber}, {"cauchy", RobustLoss::kCauchy}};
}

namespace {

template <int N>
Eigen::Matrix<double, N, N> symmetric_sqrt(const Eigen::Matrix<double, N, N>& m) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(0.5 * (m + m.transpose()));
  const Eigen::Matrix<double, N, 1> s = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return s.asDiagonal() * eig.eigenvectors().transpose();
}

// Rotation and translation uncoupled: the whitened rows 0-2 are rotation, 3-5 translation.
bool block_diagonal(const Information6d& info) {
  return info.topRightCorner<3, 3>().isZero(0) && info.bottomLeftCorner<3, 3>().isZero(0);
}

Eigen::Matrix<double, 6, 6> sqrt_information(const Information6d& info) {
  // info = U^T U; the whitened residual is U r (block by block when uncoupled, so that
  // each row belongs to the rotation or to the translation).
  if (!block_diagonal(info)) return symmetric_sqrt<6>(info);
  Eigen::Matrix<double, 6, 6> U = Eigen::Matrix<double, 6, 6>::Zero();
  U.topLeftCorner<3, 3>() = symmetric_sqrt<3>(info.topLeftCorner<3, 3>());
  U.bottomRightCorner<3, 3>() = symmetric_sqrt<3>(info.bottomRightCorner<3, 3>());
  return U;
}

// A measured pose and the square root of its information. residual(q, t) is the
// whitened error of an estimate against it: rotation 2 vec(q q_meas^-1), translation
// t - t_meas.
struct PoseMeasurement {
  PoseMeasurement(const Eigen::Isometry3d& T, const Information6d& info)
      : q_meas(Eigen::Quaterniond(T.linear()).normalized()),
        t_meas(T.translation()),
        U(sqrt_information(info)) {}

  template <typename T>
  void residual(const Eigen::Quaternion<T>& q, const Eigen::Matrix<T, 3, 1>& t, T* res) const {
    const Eigen::Quaternion<T> dq = q * q_meas.template cast<T>().conjugate();
    Eigen::Matrix<T, 6, 1> r;
    r.template head<3>() = T(2.0) * dq.vec();
    r.template tail<3>() = t - t_meas.template cast<T>();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(res);
    out = U.template cast<T>() * r;
  }

  Eigen::Quaterniond q_meas;
  Eigen::Vector3d t_meas;
  Eigen::Matrix<double, 6, 6> U;
};

// A relative pose T_ab between two vertices, compared in a's frame.
struct RelativeCost : PoseMeasurement {
  using PoseMeasurement::PoseMeasurement;

  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, T* res) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(qa), q_b(qb);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_a(ta), t_b(tb);
    const Eigen::Quaternion<T> q_a_inv = q_a.conjugate();
    residual<T>(q_a_inv * q_b, q_a_inv * (t_b - t_a), res);
    return true;
  }
};

// An absolute pose of one vertex (the anchor prior).
struct PriorCost : PoseMeasurement {
  using PoseMeasurement::PoseMeasurement;

  template <typename T>
  bool operator()(const T* qv, const T* tv, T* res) const {
    residual<T>(Eigen::Map<const Eigen::Quaternion<T>>(qv), Eigen::Map<const Eigen::Matrix<T, 3, 1>>(tv),
                res);
    return true;
  }
};

ceres::LossFunction* make_loss(const PoseGraphOptions& o, bool robust) {
  if (!robust) return nullptr;
  switch (o.loss) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(o.loss_scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(o.loss_scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

bool all_finite(const Information6d& m) { return m.allFinite(); }

}  // namespace

void PoseGraph::add_vertex(std::uint64_t id, const Eigen::Isometry3d& T, bool fixed) {
  vertices_[id] = {Eigen::Quaterniond(T.linear()).normalized(), T.translation(), fixed};
}

void PoseGraph::add_edge(const PoseGraphEdge& e) {
  if (!has_vertex(e.from) || !has_vertex(e.to))
    throw std::invalid_argument("pose graph: edge " + std::to_string(e.from) + " -> " + std::to_string(e.to) +
                                " names an unknown vertex");
  if (!all_finite(e.information) || !e.T_from_to.matrix().allFinite())
    throw std::invalid_argument("pose graph: edge " + std::to_string(e.from) + " -> " + std::to_string(e.to) +
                                " is not finite");
  edges_.push_back(e);
}

void PoseGraph::add_prior(const PoseGraphPrior& p) {
  if (!has_vertex(p.vertex))
    throw std::invalid_argument("pose graph: prior on unknown vertex " + std::to_string(p.vertex));
  if (!all_finite(p.information) || !p.T_world_vertex.matrix().allFinite())
    throw std::invalid_argument("pose graph: prior on vertex " + std::to_string(p.vertex) + " is not finite");
  priors_.push_back(p);
}

Eigen::Isometry3d PoseGraph::pose(std::uint64_t id) const {
  const Vertex& v = vertices_.at(id);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = v.q.normalized().toRotationMatrix();
  T.translation() = v.t;
  return T;
}

PoseGraphResult PoseGraph::solve(const PoseGraphOptions& o) {
  PoseGraphResult res;
  for (const auto& e : edges_) ++res.edges_by_kind[e.kind].first;
  for (const auto& p : priors_) ++res.edges_by_kind[p.kind].first;
  if (edges_.empty() && priors_.empty()) {
    res.solved = true;  // the poses stand as given
    res.status = "no edges: nothing to solve";
    return res;
  }
  // Variance groups: each kind, rotation and translation rows apart when uncoupled.
  std::vector<std::string> group_names;
  std::vector<bool> group_estimated;
  std::map<std::string, int> group_index;
  const auto estimated_kind = [&](const std::string& kind) {
    return o.weight_kinds.empty() ||
           std::find(o.weight_kinds.begin(), o.weight_kinds.end(), kind) != o.weight_kinds.end();
  };
  const auto group = [&](const std::string& name, const std::string& kind) {
    const auto [it, fresh] = group_index.emplace(name, static_cast<int>(group_names.size()));
    if (fresh) {
      group_names.push_back(name);
      group_estimated.push_back(estimated_kind(kind));
    }
    return it->second;
  };
  std::vector<std::array<int, 2>> edge_groups;  // rows 0-2, rows 3-5
  for (const auto& e : edges_)
    edge_groups.push_back(
        block_diagonal(e.information)
            ? std::array<int, 2>{group(e.kind + " rotation", e.kind), group(e.kind + " translation", e.kind)}
            : std::array<int, 2>{group(e.kind, e.kind), group(e.kind, e.kind)});
  const int prior_group = priors_.empty() ? -1 : group("prior", "");
  std::vector<double> variance(group_names.size(), 1.0), redundancy(group_names.size(), 0.0);
  const auto information = [&](std::size_t i) -> Information6d {
    const auto [gr, gt] = edge_groups[i];
    Eigen::Matrix<double, 6, 1> d;
    d << Eigen::Vector3d::Constant(1 / std::sqrt(variance[static_cast<std::size_t>(gr)])),
        Eigen::Vector3d::Constant(1 / std::sqrt(variance[static_cast<std::size_t>(gt)]));
    return d.asDiagonal() * edges_[i].information * d.asDiagonal();
  };
  // After a least-squares solve: each estimated group's variance factor from its
  // residuals and redundancy numbers, h_i = j_i^T (J^T J)^-1 j_i by a sparse
  // factorisation of the normal equations, solved for the rows of those groups only.
  const auto estimate = [&](ceres::Problem& problem, const std::vector<double*>& free_blocks) {
    if (free_blocks.empty()) return;
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks = free_blocks;
    eo.apply_loss_function = false;
    std::vector<double> r;
    ceres::CRSMatrix J;
    if (!problem.Evaluate(eo, nullptr, &r, nullptr, &J) || J.num_cols == 0) return;
    std::vector<Eigen::Triplet<double>> entries;
    for (int row = 0; row < J.num_rows; ++row)
      for (int k = J.rows[static_cast<std::size_t>(row)]; k < J.rows[static_cast<std::size_t>(row) + 1]; ++k)
        entries.emplace_back(row, J.cols[static_cast<std::size_t>(k)], J.values[static_cast<std::size_t>(k)]);
    Eigen::SparseMatrix<double> Js(J.num_rows, J.num_cols);
    Js.setFromTriplets(entries.begin(), entries.end());
    const Eigen::SparseMatrix<double> Jt = Js.transpose();  // column i: row i of J
    const Eigen::SparseMatrix<double> N = Jt * Js;
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
    if (ldlt.info() != Eigen::Success) return;
    std::vector<double> sum_r2(group_names.size(), 0.0), sum_red(group_names.size(), 0.0);
    Eigen::VectorXd j(J.num_cols);
    for (int row = 0; row < J.num_rows; ++row) {
      const auto b = static_cast<std::size_t>(row / 6);
      const int g = b < edges_.size() ? edge_groups[b][(row % 6) / 3] : prior_group;
      if (g == prior_group || !group_estimated[static_cast<std::size_t>(g)]) continue;
      j = Jt.col(row);
      if (j.squaredNorm() == 0) continue;  // a direction the edge does not measure
      const double h = j.dot(ldlt.solve(j));
      sum_r2[static_cast<std::size_t>(g)] +=
          r[static_cast<std::size_t>(row)] * r[static_cast<std::size_t>(row)];
      sum_red[static_cast<std::size_t>(g)] += std::clamp(1 - h, 0.0, 1.0);
    }
    for (std::size_t g = 0; g < group_names.size(); ++g) {
      if (!group_estimated[g] || static_cast<int>(g) == prior_group) continue;
      redundancy[g] = sum_red[g];
      if (sum_red[g] >= o.min_redundancy && sum_r2[g] > 0)
        variance[g] = std::clamp(variance[g] * sum_r2[g] / sum_red[g], 1e-8, 1e8);
    }
  };
  // One solve; `robust`: with the robust loss on the edges that ask for it;
  // `estimate_after`: then the variance factors at its solution.
  const auto run = [&](bool robust, bool estimate_after) {
    ceres::Problem::Options popt;
    popt.manifold_ownership = ceres::TAKE_OWNERSHIP;
    popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    popt.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(popt);
    const auto param = [&](Vertex& v) {
      if (!problem.HasParameterBlock(v.q.coeffs().data())) {
        problem.AddParameterBlock(v.q.coeffs().data(), 4, new ceres::EigenQuaternionManifold);
        problem.AddParameterBlock(v.t.data(), 3);
      }
    };
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      const PoseGraphEdge& e = edges_[i];
      Vertex &a = vertices_.at(e.from), &b = vertices_.at(e.to);
      param(a);
      param(b);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativeCost, 6, 4, 3, 4, 3>(
                                   new RelativeCost(e.T_from_to, information(i))),
                               make_loss(o, robust && e.robust), a.q.coeffs().data(), a.t.data(),
                               b.q.coeffs().data(), b.t.data());
    }
    for (const auto& p : priors_) {
      Vertex& v = vertices_.at(p.vertex);
      param(v);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PriorCost, 6, 4, 3>(new PriorCost(p.T_world_vertex, p.information)),
          make_loss(o, robust && p.robust), v.q.coeffs().data(), v.t.data());
    }
    // Gauge: the fixed vertices (without a prior and none fixed: the first vertex).
    bool any_fixed = false;
    for (auto& [id, v] : vertices_)
      if (v.fixed && problem.HasParameterBlock(v.t.data())) {
        problem.SetParameterBlockConstant(v.q.coeffs().data());
        problem.SetParameterBlockConstant(v.t.data());
        any_fixed = true;
      }
    if (!any_fixed && priors_.empty()) {
      for (auto& [id, v] : vertices_)
        if (problem.HasParameterBlock(v.t.data())) {
          problem.SetParameterBlockConstant(v.q.coeffs().data());
          problem.SetParameterBlockConstant(v.t.data());
          break;
        }
    }
    ceres::Solver::Options so;
    so.max_num_iterations = o.max_iterations;
    // Tight tolerances: depth edges are 1e6x stronger in some directions than in their
    // degenerate ones, and the default relative cost tolerance stops before the weak
    // directions have moved.
    so.function_tolerance = 1e-12;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 1;  // deterministic, and the runtime owns the cores
    so.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ||
                                    ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)
                                ? ceres::SPARSE_NORMAL_CHOLESKY
                                : ceres::DENSE_QR;
    so.minimizer_progress_to_stdout = false;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (estimate_after && summary.IsSolutionUsable()) {
      std::vector<double*> free_blocks;
      for (auto& [id, v] : vertices_)
        if (problem.HasParameterBlock(v.t.data()) && !problem.IsParameterBlockConstant(v.t.data())) {
          free_blocks.push_back(v.q.coeffs().data());
          free_blocks.push_back(v.t.data());
        }
      estimate(problem, free_blocks);
    }
    return summary;
  };
  // Without the robust loss first, then with it from that solution (warm_start): judged at
  // the tracked poses the graph starts from, an edge that repairs a tracking failure is
  // many sigmas off and Cauchy would drop it for good; judged at the least-squares
  // solution, only edges that disagree with the rest of the graph are. The weight rounds
  // are least-squares solves too, each followed by the estimate.
  bool any_robust = false;
  for (const auto& e : edges_) any_robust = any_robust || e.robust;
  for (const auto& p : priors_) any_robust = any_robust || p.robust;
  const bool warm = (o.warm_start && any_robust && o.loss != RobustLoss::kNone) || o.weight_rounds > 0;
  const ceres::Solver::Summary first = warm ? run(false, o.weight_rounds > 0) : ceres::Solver::Summary{};
  std::size_t round_iterations = 0;
  for (int k = 1; k < o.weight_rounds; ++k) round_iterations += run(false, true).iterations.size();
  const ceres::Solver::Summary summary = run(true, false);
  res.solved = summary.IsSolutionUsable();
  res.status = summary.BriefReport();
  res.iterations = static_cast<int>(first.iterations.size() + round_iterations + summary.iterations.size());
  res.initial_cost = warm ? first.initial_cost : summary.initial_cost;  // of the poses as given
  res.final_cost = summary.final_cost;
  for (auto& [id, v] : vertices_) v.q.normalize();
  if (o.weight_rounds > 0)
    for (std::size_t g = 0; g < group_names.size(); ++g)
      if (group_estimated[g] && static_cast<int>(g) != prior_group)
        res.sigma_factors[group_names[g]] = {std::sqrt(variance[g]), redundancy[g]};
  // Which edges the robust loss down-weights (whitened residual beyond loss_scale).
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    const PoseGraphEdge& e = edges_[i];
    const Vertex &a = vertices_.at(e.from), &b = vertices_.at(e.to);
    Eigen::Matrix<double, 6, 1> r;
    RelativeCost(e.T_from_to, information(i))(a.q.coeffs().data(), a.t.data(), b.q.coeffs().data(),
                                              b.t.data(), r.data());
    if (e.robust && o.loss != RobustLoss::kNone && r.norm() > o.loss_scale)
      ++res.edges_by_kind[e.kind].second;
  }
  for (const auto& p : priors_) {
    const Vertex& v = vertices_.at(p.vertex);
    Eigen::Matrix<double, 6, 1> r;
    PriorCost(p.T_world_vertex, p.information)(v.q.coeffs().data(), v.t.data(), r.data());
    if (p.robust && o.loss != RobustLoss::kNone && r.norm() > o.loss_scale)
      ++res.edges_by_kind[p.kind].second;
  }
  return res;
}

double chi_square_quantile(int dof, double p) {
  // z with P(Z > z) = p for a standard normal Z: 0.5 erfc(z / sqrt 2) = p, by bisection.
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  const double z = 0.5 * (lo + hi), k = dof, h = 2.0 / (9.0 * k);
  if (dof == 1) {  // exact: the square of the two-sided normal quantile
    double a = 0, b = 10;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (a + b);
      (std::erfc(mid / std::sqrt(2.0)) > p ? a : b) = mid;
    }
    return a * a;
  }
  const double c = 1 - h + z * std::sqrt(h);
  return k * c * c * c;
}

// Left perturbation, (rotation, translation) order: T_1 exp(xi) T_2 = exp(Ad_T1 xi) T_1 T_2,
// Ad_T = [R 0; [t]x R  R].
Eigen::Matrix<double, 6, 6> adjoint(const Eigen::Isometry3d& T) {
  Eigen::Matrix<double, 6, 6> Ad = Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::Matrix3d& R = T.linear();
  const Eigen::Vector3d& t = T.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  Ad.topLeftCorner<3, 3>() = R;
  Ad.bottomRightCorner<3, 3>() = R;
  Ad.bottomLeftCorner<3, 3>() = tx * R;
  return Ad;
}

Eigen::Matrix<double, 6, 6> invert_symmetric(const Eigen::Matrix<double, 6, 6>& m, double floor) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(0.5 * (m + m.transpose()));
  const Eigen::Matrix<double, 6, 1> inv = eig.eigenvalues().cwiseMax(floor).cwiseInverse();
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

void MotionCovariance::append(const Eigen::Isometry3d& T_prev_cur, const Information6d& info) {
  const Eigen::Matrix<double, 6, 6> Ad = adjoint(T_);
  covariance_ += Ad * invert_symmetric(info, floor_) * Ad.transpose();
  T_ = T_ * T_prev_cur;
  ++steps_;
}

Information6d MotionCovariance::information() const { return invert_symmetric(covariance_, 1e-300); }

}  // namespace rgbdflow::mapping
