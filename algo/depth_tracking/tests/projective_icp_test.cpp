// Projective point-to-plane ICP recovers known motions on rendered depth.
#include "rgbdflow/depth_tracking/projective_icp.hpp"

#include <gtest/gtest.h>

#include "box_scene.hpp"

namespace rgbdflow::mapping {
namespace {

double rot_err_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

struct Case {
  Eigen::Isometry3d T_world_ref, T_world_cur;
};

class IcpMotion : public ::testing::TestWithParam<int> {};

TEST_P(IcpMotion, RecoversKnownMotion) {
  const test::BoxScene scene;
  const auto k = test::vga();
  const Case cases[] = {
      {test::pose(0, 0, 0, 0, 0, 0), test::pose(0.01, 0.02, 0.0, 0.02, -0.01, 0.03)},  // small
      {test::pose(0.05, -0.1, 0.02, 0.1, 0, 0),
       test::pose(0.02, -0.05, 0.0, 0.15, 0.02, 0.08)},                                  // ~3 deg, 10 cm
      {test::pose(0, 0.3, 0, -0.5, 0, 0.5), test::pose(0.0, 0.3, 0.03, -0.5, 0, 0.52)},  // roll
  };
  const Case& c = cases[GetParam()];
  IcpOptions o;
  const DepthPyramid ref = build_pyramid(test::render_depth(scene, c.T_world_ref, k), k, o);
  const DepthPyramid cur = build_pyramid(test::render_depth(scene, c.T_world_cur, k), k, o);
  const Eigen::Isometry3d truth = c.T_world_ref.inverse() * c.T_world_cur;
  const IcpResult r = align_projective(cur, ref, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_LT((r.T_ref_cur.translation() - truth.translation()).norm(), 1e-3);
  EXPECT_LT(rot_err_deg(r.T_ref_cur, truth), 0.05);
  EXPECT_GT(r.inlier_share, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Motions, IcpMotion, ::testing::Values(0, 1, 2));

TEST(Icp, NoisyDepthStillMillimetres) {
  const test::BoxScene scene;
  const auto k = test::vga();
  const Eigen::Isometry3d a = test::pose(0, 0, 0, 0, 0, 0), b = test::pose(0.01, 0.03, 0, 0.03, 0, 0.02);
  IcpOptions o;
  const DepthPyramid ref = build_pyramid(test::render_depth(scene, a, k, 0.0019, 1), k, o);
  const DepthPyramid cur = build_pyramid(test::render_depth(scene, b, k, 0.0019, 2), k, o);
  const IcpResult r = align_projective(cur, ref, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(r.valid) << r.status;
  const Eigen::Isometry3d truth = a.inverse() * b;
  EXPECT_LT((r.T_ref_cur.translation() - truth.translation()).norm(), 3e-3);
  EXPECT_LT(rot_err_deg(r.T_ref_cur, truth), 0.15);
}

// Residuals over the depth noise (IcpOptions::noise_weighting): still millimetres on noisy
// depth, a different estimate from the unweighted one, and an information of the same size
// (the weights have a mean of one).
TEST(Icp, NoiseWeightingAlignsAndKeepsTheInformationScale) {
  const test::BoxScene scene;
  const auto k = test::vga();
  const Eigen::Isometry3d a = test::pose(0, 0, 0, 0, 0, 0), b = test::pose(0.01, 0.03, 0, 0.03, 0, 0.02);
  IcpOptions plain, weighted;
  weighted.noise_weighting = true;
  const cv::Mat da = test::render_depth(scene, a, k, 0.0019, 1),
                db = test::render_depth(scene, b, k, 0.0019, 2);
  const IcpResult rp = align_projective(build_pyramid(db, k, plain), build_pyramid(da, k, plain),
                                        Eigen::Isometry3d::Identity(), plain);
  const IcpResult rw = align_projective(build_pyramid(db, k, weighted), build_pyramid(da, k, weighted),
                                        Eigen::Isometry3d::Identity(), weighted);
  ASSERT_TRUE(rp.valid) << rp.status;
  ASSERT_TRUE(rw.valid) << rw.status;
  const Eigen::Isometry3d truth = a.inverse() * b;
  EXPECT_LT((rw.T_ref_cur.translation() - truth.translation()).norm(), 3e-3);
  EXPECT_LT(rot_err_deg(rw.T_ref_cur, truth), 0.15);
  EXPECT_GT((rw.T_ref_cur.translation() - rp.T_ref_cur.translation()).norm(), 1e-7);
  const double ratio = rw.information.trace() / rp.information.trace();
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
}

TEST(Icp, SinglePlaneIsDegenerate) {
  const auto k = test::vga();
  cv::Mat d(k.height, k.width, CV_32F, cv::Scalar(2.0f));  // a wall facing the camera
  IcpOptions o;
  const DepthPyramid p = build_pyramid(d, k, o);
  const IcpResult r = align_projective(p, p, Eigen::Isometry3d::Identity(), o);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("degenerate"), std::string::npos) << r.status;
}

TEST(Icp, NoDepthIsExplained) {
  const auto k = test::vga();
  const cv::Mat d(k.height, k.width, CV_32F, cv::Scalar(0.0f));
  IcpOptions o;
  const DepthPyramid p = build_pyramid(d, k, o);
  const IcpResult r = align_projective(p, p, Eigen::Isometry3d::Identity(), o);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("too few"), std::string::npos) << r.status;
}

}  // namespace
}  // namespace rgbdflow::mapping
