// Levenberg-Marquardt refinement of (R, unit t) over the inliers with Ceres: the
// rotation as a quaternion (EigenQuaternionManifold), the translation on the unit
// sphere (SphereManifold<3>), robust Sampson residuals. The only file with Ceres.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "rgbdflow/sfm/five_point.hpp"

namespace rgbdflow::colour {

namespace {

struct SampsonResidual {
  SampsonResidual(const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, double focal)
      : x1_(x1), x2_(x2), focal_(focal) {}

  template <class T>
  bool operator()(const T* q_xyzw, const T* t, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_xyzw);
    const Eigen::Matrix<T, 3, 3> R = q.normalized().toRotationMatrix();
    Eigen::Matrix<T, 3, 3> tx;
    tx << T(0), -t[2], t[1], t[2], T(0), -t[0], -t[1], t[0], T(0);
    const Eigen::Matrix<T, 3, 3> E = tx * R;
    const Eigen::Matrix<T, 3, 1> x1 = x1_.cast<T>(), x2 = x2_.cast<T>();
    const Eigen::Matrix<T, 3, 1> Ex1 = E * x1;
    const Eigen::Matrix<T, 3, 1> Etx2 = E.transpose() * x2;
    const T num = x2.dot(Ex1);
    const T den = Ex1(0) * Ex1(0) + Ex1(1) * Ex1(1) + Etx2(0) * Etx2(0) + Etx2(1) * Etx2(1) + T(1e-300);
    using std::sqrt;
    residual[0] = num / sqrt(den) * T(focal_);
    return true;
  }

  Eigen::Vector3d x1_, x2_;
  double focal_;
};

}  // namespace

RefineResult refine_relative_pose(const std::vector<Eigen::Vector3d>& x1,
                                  const std::vector<Eigen::Vector3d>& x2, const Eigen::Matrix3d& R0,
                                  const Eigen::Vector3d& t0, double focal_px, double huber_px,
                                  int max_iterations) {
  RefineResult out;
  out.R = R0;
  out.t = t0.normalized();
  if (x1.size() < 6) return out;
  Eigen::Quaterniond q(R0);
  q.normalize();
  double qv[4] = {q.x(), q.y(), q.z(), q.w()};
  double tv[3] = {out.t.x(), out.t.y(), out.t.z()};

  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  for (std::size_t i = 0; i < x1.size(); ++i) {
    auto* cost = new ceres::AutoDiffCostFunction<SampsonResidual, 1, 4, 3>(
        new SampsonResidual(x1[i], x2[i], focal_px));
    problem.AddResidualBlock(cost, huber_px > 0 ? new ceres::HuberLoss(huber_px) : nullptr, qv, tv);
  }
  problem.SetManifold(qv, new ceres::EigenQuaternionManifold);
  problem.SetManifold(tv, new ceres::SphereManifold<3>);

  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::DENSE_QR;
  sopt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  sopt.max_num_iterations = max_iterations;
  sopt.num_threads = 1;
  sopt.logging_type = ceres::SILENT;
  sopt.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(sopt, &problem, &summary);

  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  const Eigen::Quaterniond qr(qv[3], qv[0], qv[1], qv[2]);
  out.R = qr.normalized().toRotationMatrix();
  out.t = Eigen::Vector3d(tv[0], tv[1], tv[2]).normalized();
  return out;
}

}  // namespace rgbdflow::colour
