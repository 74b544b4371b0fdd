// Keypoints lifted onto the planes of their depth frame (plane_odometry's point
// support): on the synthetic room, each lifted point must be the true surface point
// seen at that colour pixel (exact colour-camera depth through the 2.5 cm extrinsics).
#include <algorithm>

#include <gtest/gtest.h>

#include "plane_odometry/algo/plane_points.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rp = rgbdflow::planes;
namespace rs = rgbdflow::synth;

TEST(PlanePoints, LiftedKeypointsAreTheTrueSurfacePointsAndMatchThemselves) {
  rs::Sequence seq(rs::SequenceOptions{});
  const rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  rs::Renderer r(so);
  const rgbdflow::PinholeCamera& dc = so.depth_camera;
  const rgbdflow::PinholeCamera& cc = so.color_camera;
  ASSERT_GT(so.T_color_depth.translation().norm(), 0.01);  // a real baseline to get right
  for (int i : {0, 90}) {
    const Eigen::Isometry3d T_wd = seq.T_world_camera(i);
    const auto f = r.render(seq.scene_at(i), T_wd, i);
    const rp::ExtractResult e = rp::extract_planes(f.depth, {dc.fx, dc.fy, dc.cx, dc.cy}, {});
    std::vector<rp::PlaneGeometry> geo;
    for (std::size_t k = 0; k < e.planes.size(); ++k)
      geo.push_back({e.planes[k].normal, e.planes[k].d, static_cast<int>(k + 1)});
    // A grid of keypoints over the colour image, descriptors = their pixel coordinates.
    std::vector<cv::KeyPoint> kps;
    for (int v = 8; v < cc.height; v += 16)
      for (int u = 8; u < cc.width; u += 16)
        kps.emplace_back(static_cast<float>(u), static_cast<float>(v), 4.f, -1.f, static_cast<float>(u + v));
    cv::Mat desc(static_cast<int>(kps.size()), 2, CV_32F);
    for (int k = 0; k < desc.rows; ++k)
      desc.at<float>(k, 0) = kps[k].pt.x, desc.at<float>(k, 1) = kps[k].pt.y;
    rp::LiftOptions lo;
    lo.max_points = 0;
    const rp::LiftedFeatures lf = rp::lift_features(kps, desc, {cc.fx, cc.fy, cc.cx, cc.cy}, so.T_color_depth,
                                                    geo, e.labels, {dc.fx, dc.fy, dc.cx, dc.cy}, f.depth, lo);
    EXPECT_GT(lf.size(), kps.size() / 3) << "frame " << i;
    ASSERT_EQ(lf.descriptors.rows, static_cast<int>(lf.size()));
    const cv::Mat zc = r.exact_depth(seq.scene_at(i), cc, T_wd * so.T_color_depth.inverse());
    std::vector<double> errs;
    for (std::size_t k = 0; k < lf.size(); ++k) {
      const cv::KeyPoint& kp = kps[lf.keypoint[k]];
      const float z = zc.at<float>(static_cast<int>(kp.pt.y), static_cast<int>(kp.pt.x));
      ASSERT_GT(z, 0.f);
      const Eigen::Vector3d Xc(z * (kp.pt.x - cc.cx) / cc.fx, z * (kp.pt.y - cc.cy) / cc.fy, z);
      const Eigen::Vector3d Xd = so.T_color_depth.inverse() * Xc;
      errs.push_back((Xd - lf.points[k]).norm());
      EXPECT_LT(std::abs(geo[lf.plane[k]].normal.dot(lf.points[k]) + geo[lf.plane[k]].d), 1e-9);
    }
    // Every point on the right surface (no occluded ray lifted onto a plane behind);
    // the error is the plane fit's along the ray (noisy depth, up to ~2 m, small planes).
    std::sort(errs.begin(), errs.end());
    EXPECT_LT(errs.back(), 0.03) << "frame " << i;
    EXPECT_LT(errs[errs.size() / 2], 0.002) << "frame " << i;
    EXPECT_LT(errs[errs.size() * 9 / 10], 0.005) << "frame " << i;
    // Matching a set against itself pairs every point with itself.
    rgbdflow::colour::MatchOptions mo;
    mo.algorithm = rgbdflow::colour::MatchAlgorithm::kBruteForce;
    const auto m = rp::match_lifted(lf, lf, mo);
    EXPECT_EQ(m.size(), lf.size());
    for (const auto& pm : m) EXPECT_EQ((pm.ref - pm.cur).norm(), 0.0);
  }
}
