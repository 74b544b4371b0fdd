// Pauta scale recovery (eqs. 3-5) on synthetic sets with known scale and outliers.
#include "rgbdflow/scale/pauta.hpp"

#include <gtest/gtest.h>

#include "rgbdflow/rigid/testing/synthetic_sets.hpp"

namespace rgbdflow::mapping {
namespace {

TEST(Pauta, RecoversScaleWith30PercentOutliers) {
  const auto s = test::make_sets(600, 0.3, 2.37, test::some_transform(), 11);
  const PautaResult r = estimate_scale(s.sfm, s.depth);
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT(std::abs(r.scale - 2.37) / 2.37, 1e-6);
  EXPECT_EQ(r.isotropic.ratios, 8000);
  EXPECT_GE(r.isotropic.iterations, 1);
  EXPECT_EQ(r.points_in, 600);
  EXPECT_LE(r.points_kept, 420);  // the 180 outlier points dropped (and a few unlucky inliers)
  EXPECT_GE(r.points_kept, 400);
}

TEST(Pauta, RatioRuleAloneIsNotEnoughAt30Percent) {
  // Half of all pairs touch an outlier point (1 - 0.7^2): the ratio-level rule alone
  // keeps contaminated ratios near the true scale. This pins why reject_points exists.
  const auto s = test::make_sets(600, 0.3, 2.37, test::some_transform(), 11);
  PautaOptions o;
  o.reject_points = false;
  o.max_relative_sigma = 1.0;
  const PautaResult r = estimate_scale(s.sfm, s.depth, o);
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_GT(std::abs(r.scale - 2.37) / 2.37, 1e-4);
  EXPECT_LT(r.isotropic.inliers, r.isotropic.ratios);
}

TEST(Pauta, NoisyInliersGiveSubPercentScale) {
  const auto s = test::make_sets(600, 0.3, 0.8, test::some_transform(), 12, 0.005);
  const PautaResult r = estimate_scale(s.sfm, s.depth);
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT(std::abs(r.scale - 0.8) / 0.8, 0.005);
  EXPECT_GT(r.isotropic.sigma, 0.0);
}

TEST(Pauta, SeededAndReproducible) {
  const auto s = test::make_sets(600, 0.3, 1.7, test::some_transform(), 13, 0.003);
  PautaOptions o;
  o.seed = 5;
  const PautaResult a = estimate_scale(s.sfm, s.depth, o);
  const PautaResult b = estimate_scale(s.sfm, s.depth, o);
  EXPECT_EQ(a.scale, b.scale);
  EXPECT_EQ(a.isotropic.inliers, b.isotropic.inliers);
  o.seed = 6;
  const PautaResult c = estimate_scale(s.sfm, s.depth, o);
  EXPECT_NE(a.scale, c.scale);  // another pair sample, another (close) estimate
  EXPECT_NEAR(a.scale, c.scale, 0.01);
}

TEST(Pauta, PerAxisScale) {
  // Eq. 5 assumes the SFM and depth axes coincide: no rotation, anisotropic scale.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0), m(0.3, 1.0);
  const Eigen::Vector3d sxyz(1.5, 2.0, 2.5);
  std::vector<Eigen::Vector3d> sfm, depth;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    sfm.push_back(p);
    Eigen::Vector3d d = p.cwiseProduct(sxyz) + Eigen::Vector3d(0.1, 0.2, 0.3);
    if (i % 10 < 3) d += m(rng) * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    depth.push_back(d);
  }
  PautaOptions o;
  o.per_axis = true;
  o.max_relative_sigma = 1.0;  // the isotropic ratios of an anisotropic cloud spread widely
  const PautaResult r = estimate_scale(sfm, depth, o);
  ASSERT_TRUE(r.valid) << r.status;
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(r.scale_xyz[a] - sxyz[a]) / sxyz[a], 1e-6) << "axis " << a;
}

TEST(Pauta, FewerThanThreePointsIsExplained) {
  const std::vector<Eigen::Vector3d> a = {{0, 0, 1}, {1, 0, 1}};
  const PautaResult r = estimate_scale(a, a);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("at least 3"), std::string::npos) << r.status;
}

TEST(Pauta, CoincidentPointsAreExplained) {
  const std::vector<Eigen::Vector3d> a(10, Eigen::Vector3d(1, 2, 3));
  const std::vector<Eigen::Vector3d> b(10, Eigen::Vector3d(0, 0, 1));
  const PautaResult r = estimate_scale(a, b);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("coincide"), std::string::npos) << r.status;
}

TEST(Pauta, AllOutliersAreExplained) {
  // Depth points unrelated to the SFM points: no consistent ratio.
  auto s = test::make_sets(400, 0.0, 2.0, test::some_transform(), 14);
  std::mt19937 rng(99);
  std::shuffle(s.depth.begin(), s.depth.end(), rng);
  const PautaResult r = estimate_scale(s.sfm, s.depth);
  EXPECT_FALSE(r.valid);
  EXPECT_FALSE(r.status.empty());
}

TEST(PautaFilter, IteratesUntilNoOutlier) {
  std::vector<double> v(100, 1.0);
  for (int i = 0; i < 10; ++i) v.push_back(1.0 + 0.01 * (i + 1));  // mild tail
  v.push_back(50.0);                                               // gross outlier
  const PautaSet s = pauta_filter(v, 3.0, 100);
  EXPECT_GE(s.iterations, 2);
  EXPECT_EQ(s.inliers, 100);
  EXPECT_DOUBLE_EQ(s.scale, 1.0);
}

}  // namespace
}  // namespace rgbdflow::mapping

namespace rgbdflow::mapping {
namespace {

TEST(Pauta, GroupsNeedNoCommonDepthFrame) {
  // Three keyframe pairs, each with its depth points in its own camera frame.
  std::vector<Eigen::Vector3d> sfm, depth;
  std::vector<int> groups;
  for (int g = 0; g < 3; ++g) {
    const auto s = test::make_sets(200, 0.3, 1.6, test::some_transform(), 40 + static_cast<unsigned>(g));
    Eigen::Isometry3d cam = Eigen::Isometry3d::Identity();
    cam.linear() = Eigen::AngleAxisd(0.5 * g, Eigen::Vector3d::UnitY()).toRotationMatrix();
    cam.translation() = Eigen::Vector3d(2.0 * g, 0, 0);
    for (std::size_t i = 0; i < s.sfm.size(); ++i) {
      sfm.push_back(s.sfm[i]);
      depth.push_back(cam * s.depth[i]);
      groups.push_back(g);
    }
  }
  const PautaResult grouped = estimate_scale(sfm, depth, {}, &groups);
  ASSERT_TRUE(grouped.valid) << grouped.status;
  EXPECT_LT(std::abs(grouped.scale - 1.6) / 1.6, 1e-6);
  PautaOptions loose;
  loose.max_relative_sigma = 10;
  const PautaResult mixed = estimate_scale(sfm, depth, loose);  // pairs across frames: wrong
  EXPECT_GT(std::abs(mixed.scale - 1.6) / 1.6, 1e-3);
}

}  // namespace
}  // namespace rgbdflow::mapping
