// Besl-McKay registration with iterative threshold rejection (eqs. 6-7).
#include "rgbdflow/rigid/besl.hpp"

#include <gtest/gtest.h>

#include "rgbdflow/rigid/testing/synthetic_sets.hpp"

namespace rgbdflow::mapping {
namespace {

double rotation_error_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(Besl, RecoversTransformWith30PercentOutliers) {
  const Eigen::Isometry3d T = test::some_transform();
  const auto s = test::make_sets(500, 0.3, 1.9, T, 21);
  const BeslResult r = register_points(s.sfm, s.depth, Eigen::Vector3d::Constant(1.9));
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT(rotation_error_rad(r.T_depth_sfm, T), 1e-6);
  EXPECT_LT((r.T_depth_sfm.translation() - T.translation()).norm() / T.translation().norm(), 1e-6);
  EXPECT_EQ(r.inliers.size(), 350u);
  for (int i : r.inliers) EXPECT_FALSE(s.outlier[static_cast<std::size_t>(i)]);
  ASSERT_FALSE(r.iterations.empty());
  EXPECT_EQ(r.iterations.back().rejected, 0);
  EXPECT_EQ(r.iterations.back().check_points, 350);
  EXPECT_LT(r.final_mean_abs_error_m.maxCoeff(), 1e-9);
  // Table 2 layout: thresholds in the configured order, iteration numbers running.
  for (std::size_t i = 0; i < r.iterations.size(); ++i)
    EXPECT_EQ(r.iterations[i].iteration, static_cast<int>(i) + 1);
  EXPECT_DOUBLE_EQ(r.iterations.back().threshold_m, 0.05);
}

TEST(Besl, WithoutRansacStillConvergesOnModerateOutliers) {
  const Eigen::Isometry3d T = test::some_transform();
  auto s = test::make_sets(500, 0.1, 1.0, T, 22);
  BeslOptions o;
  o.ransac = false;
  o.thresholds_m = {1.0, 0.5, 0.2, 0.1, 0.05};
  const BeslResult r = register_points(s.sfm, s.depth, Eigen::Vector3d::Ones(), o);
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT(rotation_error_rad(r.T_depth_sfm, T), 1e-6);
  EXPECT_GT(r.iterations.size(), 2u);
}

TEST(Besl, NoisyInliersGiveMillimetreError) {
  const Eigen::Isometry3d T = test::some_transform();
  const auto s = test::make_sets(500, 0.3, 1.3, T, 23, 0.004);
  const BeslResult r = register_points(s.sfm, s.depth, Eigen::Vector3d::Constant(1.3));
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT((r.T_depth_sfm.translation() - T.translation()).norm(), 0.003);
  EXPECT_LT(r.final_mean_abs_error_m.maxCoeff(), 0.005);
  EXPECT_GT(r.final_mean_abs_error_m.minCoeff(), 0.001);
}

TEST(Besl, FewerThanThreePointsIsExplained) {
  const std::vector<Eigen::Vector3d> a = {{0, 0, 1}, {1, 0, 1}};
  const BeslResult r = register_points(a, a, Eigen::Vector3d::Ones());
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("at least 3"), std::string::npos) << r.status;
}

TEST(Besl, CollinearPointsAreExplained) {
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 20; ++i) {
    a.emplace_back(0.1 * i, 0.2 * i, 1.0 + 0.05 * i);
    b.push_back(test::some_transform() * a.back());
  }
  const BeslResult r = register_points(a, b, Eigen::Vector3d::Ones());
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("collinear"), std::string::npos) << r.status;
}

TEST(Besl, AllOutliersAreExplained) {
  auto s = test::make_sets(300, 1.0, 1.0, test::some_transform(), 24);
  std::mt19937 rng(5);
  std::shuffle(s.depth.begin(), s.depth.end(), rng);
  BeslOptions o;
  o.ransac_threshold_m = 0.01;
  const BeslResult r = register_points(s.sfm, s.depth, Eigen::Vector3d::Ones(), o);
  EXPECT_FALSE(r.valid);
  EXPECT_FALSE(r.status.empty());
  o.ransac = false;
  const BeslResult r2 = register_points(s.sfm, s.depth, Eigen::Vector3d::Ones(), o);
  EXPECT_FALSE(r2.valid);
  EXPECT_NE(r2.status.find("rejected"), std::string::npos) << r2.status;
}

TEST(RigidSvd, ExactOnThreePoints) {
  const Eigen::Isometry3d T = test::some_transform();
  const std::vector<Eigen::Vector3d> a = {{0, 0, 1}, {1, 0, 2}, {0, 1, 3}};
  std::vector<Eigen::Vector3d> b;
  for (const auto& p : a) b.push_back(T * p);
  const Eigen::Isometry3d r = rigid_svd(a, b);
  EXPECT_LT((r.matrix() - T.matrix()).norm(), 1e-12);
}

}  // namespace
}  // namespace rgbdflow::mapping
