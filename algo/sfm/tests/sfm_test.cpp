// Algorithm tier of rgbdflow_sfm: five-point, triangulation and the colour-depth
// lookup on synthetic data with known truth.
#include <gtest/gtest.h>

#include <random>

#include "rgbdflow/sfm/depth_lookup.hpp"
#include "rgbdflow/sfm/five_point.hpp"
#include "rgbdflow/sfm/testing/synthetic_pair.hpp"
#include "rgbdflow/sfm/triangulation.hpp"

namespace rgbdflow::colour {
namespace {

using testing::direction_error_deg;
using testing::make_motion;
using testing::make_pair;
using testing::rotation_error_deg;

TEST(FivePoint, RecoversKnownMotion) {
  const auto T = make_motion(3.0, -1.5, 0.7, Eigen::Vector3d(0.12, -0.03, 0.05));
  const auto p = make_pair(T, 400, 0.5, 0.0, 1);
  const auto r = estimate_five_point(p.ref_px, p.cur_px, p.K, {});
  ASSERT_TRUE(r.valid) << r.status;
  EXPECT_TRUE(r.refined);
  EXPECT_LT(rotation_error_deg(r.R_cur_ref, T.rotation()), 0.1);
  EXPECT_LT(direction_error_deg(r.t_cur_ref, T.translation()), 1.0);
  EXPECT_NEAR(r.t_cur_ref.norm(), 1.0, 1e-9);
  EXPECT_GT(r.inliers, 360);
  EXPECT_LT(r.residual_px, 1.0);
  // T_ref_cur is the inverse, translation still unit.
  EXPECT_TRUE((r.T_ref_cur.linear() * r.R_cur_ref).isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  EXPECT_LT(direction_error_deg(r.T_ref_cur.translation(), T.inverse().translation()), 1.0);
}

TEST(FivePoint, RefinementDoesNotHurtAndHelpsOnAverage) {
  double err_off = 0, err_on = 0;
  for (unsigned s = 0; s < 10; ++s) {
    const auto T = make_motion(2.0, 1.0, -0.5, Eigen::Vector3d(0.12, 0.02, 0.04));
    const auto p = make_pair(T, 200, 1.0, 0.2, 100 + s);
    FivePointOptions o;
    o.refine = false;
    const auto a = estimate_five_point(p.ref_px, p.cur_px, p.K, o);
    o.refine = true;
    const auto b = estimate_five_point(p.ref_px, p.cur_px, p.K, o);
    ASSERT_TRUE(a.valid && b.valid);
    err_off += direction_error_deg(a.t_cur_ref, T.translation());
    err_on += direction_error_deg(b.t_cur_ref, T.translation());
  }
  EXPECT_LE(err_on, err_off * 1.05);
  EXPECT_LT(err_on / 10, 2.0);
  std::printf("mean direction error over 10 pairs: LM off %.3f deg, on %.3f deg\n", err_off / 10,
              err_on / 10);
}

TEST(FivePoint, RejectsHalfOutliers) {
  const auto T = make_motion(-2.0, 0.5, 0.2, Eigen::Vector3d(-0.1, 0.02, 0.04));
  const auto p = make_pair(T, 500, 0.5, 0.5, 2);
  const auto r = estimate_five_point(p.ref_px, p.cur_px, p.K, {});
  ASSERT_TRUE(r.valid) << r.status;
  int outliers = 0, outliers_kept = 0, inliers = 0, inliers_kept = 0;
  for (std::size_t i = 0; i < p.outlier.size(); ++i) {
    if (p.outlier[i]) {
      ++outliers;
      outliers_kept += r.inlier_mask[i];
    } else {
      ++inliers;
      inliers_kept += r.inlier_mask[i];
    }
  }
  ASSERT_GT(outliers, 200);
  // A random outlier can fall within 1 px of its epipolar line by chance (~1 %).
  EXPECT_LT(outliers_kept, outliers * 0.03);
  EXPECT_GT(inliers_kept, inliers * 0.9);
  EXPECT_LT(rotation_error_deg(r.R_cur_ref, T.rotation()), 0.1);
  EXPECT_LT(direction_error_deg(r.t_cur_ref, T.translation()), 1.0);
}

TEST(FivePoint, FewerThanFiveMatchesIsReported) {
  const auto p = make_pair(make_motion(1, 0, 0, {0.1, 0, 0}), 4, 0.0, 0.0, 3);
  const auto r = estimate_five_point(p.ref_px, p.cur_px, p.K, {});
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("fewer than 5"), std::string::npos) << r.status;
  const auto e = estimate_five_point({}, {}, p.K, {});
  EXPECT_FALSE(e.valid);
}

TEST(FivePoint, PureRotationIsDegenerate) {
  const auto p = make_pair(make_motion(4.0, 1.0, 0.0, Eigen::Vector3d::Zero()), 300, 0.3, 0.0, 4);
  const auto r = estimate_five_point(p.ref_px, p.cur_px, p.K, {});
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.status.find("degenerate"), std::string::npos) << r.status;
  // Rotation itself is still well determined and reported.
  EXPECT_LT(rotation_error_deg(r.R_cur_ref, make_motion(4.0, 1.0, 0.0, Eigen::Vector3d::Zero()).rotation()),
            0.2);
}

TEST(FivePoint, PriorRejectsMatchesInconsistentWithDepth) {
  const auto T = make_motion(2.0, 0.0, 0.0, Eigen::Vector3d(0.08, 0.0, 0.0));
  const auto p = make_pair(T, 300, 0.5, 0.4, 5);
  std::vector<std::optional<Eigen::Vector3d>> X(p.X_ref.begin(), p.X_ref.end());
  X[0].reset();  // no depth: kept whatever it is
  const auto rej = reject_by_prior(X, p.cur_px, T, p.K, 5.0);
  EXPECT_EQ(rej.checked, static_cast<int>(X.size()) - 1);
  int outliers_kept = 0, inliers_lost = 0;
  for (std::size_t i = 1; i < X.size(); ++i) {
    if (p.outlier[i])
      outliers_kept += rej.keep[i];
    else
      inliers_lost += 1 - rej.keep[i];
  }
  EXPECT_EQ(inliers_lost, 0);
  EXPECT_LT(outliers_kept, 5);
  EXPECT_EQ(rej.keep[0], 1);
}

TEST(Triangulation, IntersectsExactlyAndLinksScale) {
  const auto T = make_motion(2.0, 1.0, 0.0, Eigen::Vector3d(0.2, 0.0, 0.05));
  const auto p = make_pair(T, 200, 0.0, 0.0, 6);
  const double baseline = T.translation().norm();
  Eigen::Isometry3d T_unit = T;
  T_unit.translation() /= baseline;  // what five_point gives: unit baseline
  const auto tri = triangulate(p.ref_px, p.cur_px, p.K, T_unit, {});
  ASSERT_GT(tri.points.size(), 150u);
  std::unordered_map<int, double> z_unit, z_metric;
  for (const auto& q : tri.points) {
    EXPECT_LT((q.X_ref * baseline - p.X_ref[q.input]).norm(), 1e-6 * p.X_ref[q.input].norm());
    z_unit[q.input] = q.X_ref.z();
    z_metric[q.input] = p.X_ref[q.input].z();
  }
  const auto link = link_scale(z_metric, z_unit, 10);
  ASSERT_TRUE(link.valid);
  EXPECT_NEAR(link.scale, baseline, 1e-9);
  EXPECT_FALSE(link_scale(z_metric, {}, 10).valid);
}

TEST(Triangulation, RejectsBadRaysAndOutliers) {
  const auto T = make_motion(1.0, 0.0, 0.0, Eigen::Vector3d(1.0, 0.0, 0.0));
  auto p = make_pair(T, 100, 0.0, 0.3, 7, 1.0, 3.0);
  const auto tri = triangulate(p.ref_px, p.cur_px, p.K, T, {});
  for (const auto& q : tri.points) EXPECT_FALSE(p.outlier[q.input]);
  EXPECT_GT(tri.rejected_reprojection + tri.rejected_cheirality, 20);
}

TEST(Triangulation, RefinementLowersReprojectionErrorAndIsExactOnExactData) {
  const auto T = make_motion(2.0, 1.0, 0.0, Eigen::Vector3d(0.15, 0.0, 0.03));
  const auto p = make_pair(T, 300, 0.5, 0.0, 11);
  TriangulationOptions dlt;
  dlt.refine_iterations = 0;
  dlt.max_reprojection_px = 10;
  TriangulationOptions gn = dlt;
  gn.refine_iterations = 5;
  const auto a = triangulate(p.ref_px, p.cur_px, p.K, T, dlt);
  const auto b = triangulate(p.ref_px, p.cur_px, p.K, T, gn);
  ASSERT_EQ(a.points.size(), b.points.size());
  const std::vector<Eigen::Isometry3d> views = {Eigen::Isometry3d::Identity(), T};
  const auto cost = [&](const Eigen::Vector3d& X, int i) {
    double c = 0;
    const Eigen::Vector2d obs[2] = {{p.ref_px[i].x, p.ref_px[i].y}, {p.cur_px[i].x, p.cur_px[i].y}};
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector3d y = p.K * (views[j] * X);
      c += (y.head<2>() / y.z() - obs[j]).squaredNorm();
    }
    return c;
  };
  double sum_a = 0, sum_b = 0;
  for (std::size_t k = 0; k < a.points.size(); ++k) {
    const double ca = cost(a.points[k].X_ref, a.points[k].input);
    const double cb = cost(b.points[k].X_ref, b.points[k].input);
    EXPECT_LE(cb, ca * (1 + 1e-9) + 1e-12);  // never worse than the DLT point
    sum_a += ca;
    sum_b += cb;
  }
  EXPECT_LT(sum_b, sum_a);  // pixel-space DLT is already close: ~1 % lower cost here
  // Exact data: the refined point is the true point.
  const auto e = make_pair(T, 50, 0.0, 0.0, 12);
  const auto c = triangulate(e.ref_px, e.cur_px, e.K, T, gn);
  for (const auto& q : c.points) EXPECT_LT((q.X_ref - e.X_ref[q.input]).norm(), 1e-9);
}

TEST(Triangulation, MultiViewTrackBeatsTwoView) {
  // Five keyframes 6 cm apart along x; a point is seen by all, noise 0.5 px.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.5);
  std::uniform_real_distribution<double> xy(-0.8, 0.8), zz(1.5, 3.0);
  const Eigen::Matrix3d K = testing::test_K();
  std::vector<Eigen::Isometry3d> T_cam_world;
  for (int k = 0; k < 5; ++k) {
    Eigen::Isometry3d T = make_motion(0.5 * k, 0.0, 0.0, Eigen::Vector3d::Zero());
    T.translation() = -T.linear() * Eigen::Vector3d(0.06 * k, 0.0, 0.0);
    T_cam_world.push_back(T);
  }
  double err2 = 0, err5 = 0;
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d X(xy(rng), 0.5 * xy(rng), zz(rng));
    std::vector<Eigen::Vector2d> px;
    for (const auto& T : T_cam_world) {
      const Eigen::Vector3d y = K * (T * X);
      px.push_back(y.head<2>() / y.z() + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    // Two-view point of the last pair, then the track over all five keyframes.
    const Eigen::Isometry3d T_43 = T_cam_world[4] * T_cam_world[3].inverse();
    TriangulationOptions o;
    o.max_reprojection_px = 100;
    o.min_angle_deg = 0;
    const auto two =
        triangulate({cv::Point2d(px[3].x(), px[3].y())}, {cv::Point2d(px[4].x(), px[4].y())}, K, T_43, o);
    if (two.points.empty()) continue;
    const Eigen::Vector3d X2 = T_cam_world[3].inverse() * two.points[0].X_ref;
    Eigen::Vector3d X5 = X2;
    double worst = 0;
    ASSERT_TRUE(refine_point(T_cam_world, px, K, 5, X5, &worst));
    EXPECT_LT(worst, 3.0);
    err2 += (X2 - X).norm();
    err5 += (X5 - X).norm();
    ++n;
  }
  ASSERT_GT(n, 150);
  EXPECT_LT(err5, 0.4 * err2) << "two-view " << err2 / n << " m, five-view " << err5 / n << " m";
  EXPECT_GT(max_ray_angle_deg(T_cam_world, Eigen::Vector3d(0, 0, 2)), 6.0);
}

TEST(Triangulation, RefinePointRefusesPointsBehindACamera) {
  const std::vector<Eigen::Isometry3d> views = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  Eigen::Vector3d X(0, 0, -1);
  EXPECT_FALSE(refine_point(views, {Eigen::Vector2d(319.5, 239.5), Eigen::Vector2d(319.5, 239.5)},
                            testing::test_K(), 5, X));
  EXPECT_EQ(X, Eigen::Vector3d(0, 0, -1));
}

TEST(DepthLookup, SameCameraAndExtrinsics) {
  PinholeCamera dc{640, 480, 525, 525, 319.5, 239.5};
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(2.0f));
  depth.at<float>(100, 100) = 0.f;                // hole: the neighbourhood still has enough support
  depth(cv::Rect(300, 200, 10, 10)).setTo(1.0f);  // a step: keypoints at its edge are refused
  const ColourDepth same(depth, dc, dc, Eigen::Isometry3d::Identity());
  auto X = same.point_colour(319.5, 239.5);
  ASSERT_TRUE(X);
  EXPECT_NEAR(X->z(), 2.0, 1e-6);
  EXPECT_TRUE(same.point_colour(100, 100));
  EXPECT_FALSE(same.point_colour(300, 205));  // on the step edge
  EXPECT_FALSE(same.point_colour(0, 0));      // border

  // Colour camera shifted 5 cm along x and at half resolution: a fronto-parallel
  // plane at 2 m stays a plane at 2 m; the point maps back into the depth frame.
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  T_color_depth.translation() = Eigen::Vector3d(-0.05, 0, 0);
  PinholeCamera cc{320, 240, 262.5, 262.5, 159.75, 119.75};
  cv::Mat flat(480, 640, CV_32F, cv::Scalar(2.0f));
  const ColourDepth shifted(flat, dc, cc, T_color_depth);
  auto Y = shifted.point_depth(160, 120);
  ASSERT_TRUE(Y);
  EXPECT_NEAR(Y->z(), 2.0, 1e-5);
  const Eigen::Vector3d expected =
      T_color_depth.inverse() * Eigen::Vector3d((160 - 159.75) * 2 / 262.5, (120 - 119.75) * 2 / 262.5, 2.0);
  EXPECT_LT((*Y - expected).norm(), 1e-6);
}

}  // namespace
}  // namespace rgbdflow::colour
