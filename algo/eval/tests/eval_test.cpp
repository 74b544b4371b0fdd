// `rgbdflow eval` algorithm: ATE / RPE against hand-derived test vectors that pin the
// TUM RGB-D benchmark definitions (evaluate_ate.py, evaluate_rpe.py --fixed_delta).
// Each expected value is derived in the comment above its test.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <unistd.h>

#include <gtest/gtest.h>

#include "rgbdflow/eval/eval_report.hpp"
#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/io/trajectory.hpp"

namespace {

using rgbdflow::eval::Alignment;
using rgbdflow::eval::DeltaUnit;
using rgbdflow::io::TimedPose;
constexpr double kTol = 1e-9;  // well inside the required 1e-6 m agreement with the TUM reference

Eigen::Isometry3d make_T(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

Eigen::Isometry3d pose_at(const Eigen::Vector3d& p, double yaw = 0) {
  return make_T(Eigen::Vector3d::UnitZ(), yaw, p);
}

// Box-corner test vector. Ground truth: the 8 corners of [0,2]x[0,1]x[0,0.5]
// (centred: (±1, ±0.5, ±0.25), sx, sy, sz the signs). Perturbation
// e = (u·sx·sy + w·sx·sy·sz) ẑ with u = 0.03, w = 0.01. The patterns sx·sy and
// sx·sy·sz are orthogonal to 1, sx, sy, sz over the corners, so Σe = 0 and
// Σ p_c e^T = 0: the cross-covariance is Σ p_c p_c^T (symmetric positive definite)
// and the optimal rigid alignment is exactly the transform used to build the
// estimate. Residuals are |e| = |u ± w| = 0.04 (4 corners) or 0.02 (4 corners):
//   RMSE = sqrt((4·0.04² + 4·0.02²)/8) = sqrt(0.001) = 0.0316227766...,
//   mean = 0.03, median = (0.02 + 0.04)/2 = 0.03, min 0.02, max 0.04, std 0.01.
struct BoxVector {
  std::vector<TimedPose> gt, est;
  std::vector<Eigen::Vector3d> gt_c, e;
};
BoxVector box_vector(const Eigen::Isometry3d& T_gt_est, double scale) {
  BoxVector v;
  int k = 0;
  for (int ix = 0; ix < 2; ++ix)
    for (int iy = 0; iy < 2; ++iy)
      for (int iz = 0; iz < 2; ++iz, ++k) {
        const double sx = ix ? 1 : -1, sy = iy ? 1 : -1, sz = iz ? 1 : -1;
        const Eigen::Vector3d p(1 + sx, 0.5 + 0.5 * sy, 0.25 + 0.25 * sz);
        const Eigen::Vector3d e(0, 0, 0.03 * sx * sy + 0.01 * sx * sy * sz);
        v.gt_c.push_back(p - Eigen::Vector3d(1, 0.5, 0.25));
        v.e.push_back(e);
        const double t = 0.1 * k;
        v.gt.push_back({t, pose_at(p, 0.3 * k)});
        // est = (scale R)^-1 (gt + e - t): aligning est onto gt recovers T_gt_est.
        const Eigen::Vector3d q = T_gt_est.inverse() * (p + e) / scale;
        v.est.push_back({t, pose_at(q, -0.2 * k)});
      }
  return v;
}

TEST(EvalAte, RigidBoxVectorRecoversTransformAndHandDerivedErrors) {
  const Eigen::Isometry3d T = make_T({1, 2, 3}, 0.7, {0.5, -1.0, 2.0});
  const auto v = box_vector(T, 1.0);
  const auto r = rgbdflow::eval::evaluate_ate(v.gt, v.est, {Alignment::kRigid});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.count, 8u);
  EXPECT_NEAR(r.stats.rmse, std::sqrt(0.001), kTol);
  EXPECT_NEAR(r.stats.mean, 0.03, kTol);
  EXPECT_NEAR(r.stats.median, 0.03, kTol);
  EXPECT_NEAR(r.stats.min, 0.02, kTol);
  EXPECT_NEAR(r.stats.max, 0.04, kTol);
  EXPECT_NEAR(r.stats.std, 0.01, kTol);
  EXPECT_NEAR((r.T_gt_est.R - T.rotation()).norm(), 0, 1e-12);
  EXPECT_NEAR((r.T_gt_est.t - T.translation()).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(r.T_gt_est.scale, 1.0);
  // Per-pose errors in gt time order: corner k has |u·sx·sy + w·sx·sy·sz|.
  for (std::size_t k = 0; k < 8; ++k) EXPECT_NEAR(r.errors_m[k], v.e[k].norm(), kTol) << k;
}

// Same vector with the estimate also scaled by 1/2.5. Rigid alignment cannot undo
// the scale; similarity alignment (Umeyama) gives, with G = Σ|p_c|² = 8·(1 + 0.25 +
// 0.0625) = 10.5 and E = Σ|e|² = 4·0.04² + 4·0.02² = 0.008 (cross terms vanish):
//   s = 2.5 · G / (G + E)  (aligning gt+e onto gt shrinks by G/(G+E)),
//   residual_i = (s'-1) p_c,i + s' e_i with s' = G/(G+E),
//   RMSE² = ((s'-1)² G + s'² E) / 8   (Σ p_c·e = 0).
TEST(EvalAte, SimilarityBoxVectorRecoversScale) {
  const Eigen::Isometry3d T = make_T({-1, 0.5, 2}, 1.9, {3.0, 0.2, -0.7});
  const auto v = box_vector(T, 2.5);
  const double G = 10.5, E = 0.008, sp = G / (G + E);
  const auto r = rgbdflow::eval::evaluate_ate(v.gt, v.est, {Alignment::kSimilarity});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.T_gt_est.scale, 2.5 * sp, 1e-12);
  EXPECT_NEAR(r.stats.rmse, std::sqrt(((sp - 1) * (sp - 1) * G + sp * sp * E) / 8), kTol);
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_NEAR(r.errors_m[k], ((sp - 1) * v.gt_c[k] + sp * v.e[k]).norm(), kTol) << k;
  EXPECT_NEAR((r.T_gt_est.R - T.rotation()).norm(), 0, 1e-12);

  // Rigid on the scaled estimate: strictly worse than the similarity fit.
  const auto rigid = rgbdflow::eval::evaluate_ate(v.gt, v.est, {Alignment::kRigid});
  ASSERT_TRUE(rigid.ok);
  EXPECT_GT(rigid.stats.rmse, 10 * r.stats.rmse);
}

// Alignment "none": errors are the raw distances. Estimate = gt + (0.1, 0, 0) except
// one pose off by (0, 0.3, 0.4) (distance 0.5): errors 0.1 x7, 0.5 x1;
// RMSE = sqrt((7·0.01 + 0.25)/8) = sqrt(0.04) = 0.2, mean = 0.15, median 0.1, max 0.5.
TEST(EvalAte, NoAlignmentRawDistances) {
  const auto v = box_vector(Eigen::Isometry3d::Identity(), 1.0);
  std::vector<TimedPose> est = v.gt;
  for (std::size_t k = 0; k < est.size(); ++k)
    est[k].T_world_camera.translation() += k == 5 ? Eigen::Vector3d(0, 0.3, 0.4) : Eigen::Vector3d(0.1, 0, 0);
  const auto r = rgbdflow::eval::evaluate_ate(v.gt, est, {Alignment::kNone});
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.stats.rmse, 0.2, kTol);
  EXPECT_NEAR(r.stats.mean, 0.15, kTol);
  EXPECT_NEAR(r.stats.median, 0.1, kTol);
  EXPECT_NEAR(r.stats.max, 0.5, kTol);
}

// Association (associate.py): gt at 100 Hz over [0, 0.99] s, estimate at 30 Hz over
// [0, 2) s with +3 ms offset. Each estimate's nearest gt is 3 ms (or 7 ms) away and
// unique, so every estimate with stamp < 0.99 + 0.02 is matched: j/30 + 0.003 < 1.01
// ⇔ j ≤ 30 → 31 pairs (two estimates are 33 ms apart, so no gt is a candidate of
// both within 20 ms of each: the greedy pass takes every estimate's nearest).
TEST(EvalAte, AssociationLikeAssociatePy) {
  std::vector<TimedPose> gt, est;
  for (int k = 0; k < 100; ++k) gt.push_back({0.01 * k, pose_at({0.01 * k, 0, 0})});
  for (int j = 0; j < 60; ++j) est.push_back({j / 30.0 + 0.003, pose_at({j / 30.0, 0, 0})});
  auto r = rgbdflow::eval::evaluate_ate(gt, est, {Alignment::kNone, 0.0, 0.02});
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.stats.count, 31u);
  // j = 1: 1/30 + 0.003 = 0.03633 s; 0.04 is 3.7 ms away, 0.03 is 6.3 ms: gt 0.04,
  // position error 0.04 - 1/30.
  EXPECT_NEAR(r.gt_stamps_s[1], 0.04, 1e-12);
  EXPECT_NEAR(r.errors_m[1], 0.04 - 1 / 30.0, kTol);
  // A shift of the estimate clock by +1.5 s leaves no pair within the window.
  r = rgbdflow::eval::evaluate_ate(gt, est, {Alignment::kNone, 1.5, 0.02});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("timestamp pairs"), std::string::npos) << r.error;
}

// RPE test vector 1 (per frame): gt_i = (0.1 i, 0, 0) with identity rotation, stamps
// 0.1 i, n = 10. Estimate = T (any rigid transform) · gt_i, translated by δ(-1)^i ŷ.
// Then Q_j^-1 Q_i has translation (−0.1, 2δ(−1)^i, 0) in the estimate frames and
// P_j^-1 P_i = (−0.1, 0, 0): E = translation (0, ∓2δ, 0), trans error 2δ, rot 0.
// Pairs: j = i + 1, and the script drops every pair whose j is the last pose, so
// i = 0..7: 8 pairs.
TEST(EvalRpe, PerFrameAlternatingOffset) {
  const double delta = 0.004;
  const Eigen::Isometry3d T = make_T({0, 1, 1}, -0.4, {1, 2, 3});
  std::vector<TimedPose> gt, est;
  for (int i = 0; i < 10; ++i) {
    gt.push_back({0.1 * i, pose_at({0.1 * i, 0, 0})});
    Eigen::Isometry3d Q = gt.back().T_world_camera;
    Q.translation() += Eigen::Vector3d(0, delta * (i % 2 ? -1 : 1), 0);
    est.push_back({0.1 * i, T * Q});
  }
  const auto r = rgbdflow::eval::evaluate_rpe(gt, est, {1.0, DeltaUnit::kFrames});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.trans_m.count, 8u);
  EXPECT_NEAR(r.trans_m.rmse, 2 * delta, kTol);
  EXPECT_NEAR(r.trans_m.max, 2 * delta, kTol);
  EXPECT_NEAR(r.rot_deg.max, 0, 1e-6);
}

// RPE test vector 2 (per second, rotation): n = 30 poses at 0.1 s on the x axis;
// estimate pose i = gt position with yaw a_i = α·i about its own origin.
// With Δ = p_i − p_j (|Δ| = 0.1·|j−i|, along x) and R = Rz(a_i − a_j):
//   rotation error = |a_i − a_j| = α·|i − j|,
//   translation error = |(Rz(a_j) − I) Δ| = |Δ| · 2|sin(a_j / 2)|.
// delta = 1 s: j = i + 10 (nearest stamp); pairs with j = 29 (the last) or beyond
// are dropped: i = 0..18, 19 pairs.
TEST(EvalRpe, PerSecondYawDrift) {
  const double alpha = 0.01;
  std::vector<TimedPose> gt, est;
  for (int i = 0; i < 30; ++i) {
    gt.push_back({0.1 * i, pose_at({0.1 * i, 0, 0})});
    est.push_back({0.1 * i, pose_at({0.1 * i, 0, 0}, alpha * i)});
  }
  const auto r = rgbdflow::eval::evaluate_rpe(gt, est, {1.0, DeltaUnit::kSeconds});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.trans_errors_m.size(), 19u);
  double sum2 = 0;
  for (int i = 0; i < 19; ++i) {
    const int j = i + 10;
    const double expect = 1.0 * 2 * std::abs(std::sin(alpha * j / 2));
    EXPECT_NEAR(r.trans_errors_m[i], expect, kTol) << i;
    EXPECT_NEAR(r.rot_errors_rad[i], 10 * alpha, 1e-9) << i;
    sum2 += expect * expect;
  }
  EXPECT_NEAR(r.trans_m.rmse, std::sqrt(sum2 / 19), kTol);
  EXPECT_NEAR(r.rot_deg.rmse, 10 * alpha * 180 / M_PI, 1e-7);
  // Per frame on the same data: 28 pairs, rotation α each.
  const auto f = rgbdflow::eval::evaluate_rpe(gt, est, {1.0, DeltaUnit::kFrames});
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.trans_m.count, 28u);
  EXPECT_NEAR(f.rot_deg.mean, alpha * 180 / M_PI, 1e-7);
}

// find_closest_index is the script's binary search: exact hits, nearest otherwise,
// clamped at both ends.
TEST(EvalRpe, FindClosestIndex) {
  const std::vector<double> L{0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(rgbdflow::eval::find_closest_index(L, 2.9), 3u);
  EXPECT_EQ(rgbdflow::eval::find_closest_index(L, 3.0), 3u);
  EXPECT_EQ(rgbdflow::eval::find_closest_index(L, -5), 0u);
  EXPECT_EQ(rgbdflow::eval::find_closest_index(L, 99), 7u);
  EXPECT_EQ(rgbdflow::eval::find_closest_index(L, 6.4), 6u);
}

// Ground truth against itself: zero ATE (every alignment) and zero RPE, also after
// writing and reading back the TUM file.
TEST(EvalZero, GroundTruthAgainstItself) {
  std::vector<TimedPose> gt;
  for (int i = 0; i < 50; ++i)
    gt.push_back(
        {5.0 + i / 30.0, make_T({0.3, 1, 0.2}, 0.05 * i, {std::sin(0.1 * i), 0.01 * i, std::cos(0.1 * i)})});
  const auto dir = std::filesystem::temp_directory_path() / ("rgbdflow_eval_" + std::to_string(::getpid()));
  const std::string path = (dir / "gt.txt").string();
  ASSERT_TRUE(rgbdflow::io::write_tum_trajectory(path, gt).ok);
  const auto back = rgbdflow::io::read_tum_trajectory(path);
  ASSERT_TRUE(back.ok) << back.error;
  for (auto a : {Alignment::kNone, Alignment::kRigid, Alignment::kSimilarity}) {
    const auto r = rgbdflow::eval::evaluate_ate(gt, back.poses, {a});
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.stats.count, 50u);
    EXPECT_LT(r.stats.max, 1e-8) << rgbdflow::eval::alignment_name(a);
  }
  for (auto u : {DeltaUnit::kFrames, DeltaUnit::kSeconds}) {
    const auto r = rgbdflow::eval::evaluate_rpe(gt, back.poses, {1.0, u});
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(r.trans_m.max, 1e-8);
    EXPECT_LT(r.rot_deg.max, 1e-5);
  }
  // The plot is written (a PNG file exists and is not empty).
  rgbdflow::eval::AteResult ate = rgbdflow::eval::evaluate_ate(gt, back.poses);
  const std::string png = (dir / "plot.png").string();
  ASSERT_TRUE(rgbdflow::eval::plot_top_view(png, ate, "self").ok);
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove_all(dir);
}

// Pinned vector from an independent implementation (vectors/reference.py: pure
// Python, Horn's quaternion method with a Jacobi eigen-solver, associate.py's
// all-pairs scan): a 100 Hz helix ground truth and a 30 Hz estimate with 3 ms offset,
// 2 ms clock jitter, a rigid misalignment, scale 0.8 and smooth perturbations.
// Expected figures as printed by `python3 reference.py` (12 decimals).
std::string vector_file(const std::string& name) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  return std::string(src ? src : RGBDFLOW_DATA_TEST_SOURCE_DIR) + "/algo/eval/tests/vectors/" + name;
}

TEST(EvalPinned, IndependentReferenceImplementation) {
  const auto gt = rgbdflow::io::read_tum_trajectory(vector_file("gt.txt"));
  const auto est = rgbdflow::io::read_tum_trajectory(vector_file("est.txt"));
  ASSERT_TRUE(gt.ok) << gt.error;
  ASSERT_TRUE(est.ok) << est.error;
  constexpr double kPin = 1e-9;  // the reference prints 12 decimals; 1e-6 m is required

  auto r = rgbdflow::eval::evaluate_ate(gt.poses, est.poses, {Alignment::kRigid});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.stats.count, 88u);
  EXPECT_NEAR(r.stats.rmse, 0.207639430342, kPin);
  EXPECT_NEAR(r.stats.mean, 0.191950718221, kPin);
  EXPECT_NEAR(r.stats.median, 0.186290162166, kPin);
  EXPECT_NEAR(r.stats.std, 0.079177362971, kPin);
  EXPECT_NEAR(r.stats.min, 0.072778330966, kPin);
  EXPECT_NEAR(r.stats.max, 0.335468939362, kPin);

  r = rgbdflow::eval::evaluate_ate(gt.poses, est.poses, {Alignment::kSimilarity});
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.T_gt_est.scale, 1.246161202402, kPin);
  EXPECT_NEAR(r.stats.rmse, 0.009690487605, kPin);
  EXPECT_NEAR(r.stats.mean, 0.009031368305, kPin);
  EXPECT_NEAR(r.stats.median, 0.008869237700, kPin);
  EXPECT_NEAR(r.stats.max, 0.018390143931, kPin);

  r = rgbdflow::eval::evaluate_ate(gt.poses, est.poses, {Alignment::kNone});
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.stats.rmse, 1.267081035956, kPin);
  EXPECT_NEAR(r.stats.median, 1.248921027711, kPin);

  auto p = rgbdflow::eval::evaluate_rpe(gt.poses, est.poses, {1.0, DeltaUnit::kFrames});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.trans_m.count, 86u);
  EXPECT_NEAR(p.trans_m.rmse, 0.017399849344, kPin);
  EXPECT_NEAR(p.trans_m.mean, 0.015556034700, kPin);
  EXPECT_NEAR(p.trans_m.median, 0.014726177553, kPin);
  EXPECT_NEAR(p.trans_m.max, 0.036507027760, kPin);
  EXPECT_NEAR(p.rot_deg.rmse, 0.408048990554, 1e-7);
  EXPECT_NEAR(p.rot_deg.mean, 0.354976012389, 1e-7);
  EXPECT_NEAR(p.rot_deg.max, 0.771141444039, 1e-7);

  p = rgbdflow::eval::evaluate_rpe(gt.poses, est.poses, {1.0, DeltaUnit::kSeconds});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.trans_m.count, 57u);
  EXPECT_NEAR(p.trans_m.rmse, 0.265555110824, kPin);
  EXPECT_NEAR(p.trans_m.mean, 0.265498355743, kPin);
  EXPECT_NEAR(p.trans_m.median, 0.265190224076, kPin);
  EXPECT_NEAR(p.trans_m.max, 0.282523799743, kPin);
  EXPECT_NEAR(p.rot_deg.rmse, 0.523912268218, 1e-7);
  EXPECT_NEAR(p.rot_deg.max, 0.785857905037, 1e-7);
}

}  // namespace
