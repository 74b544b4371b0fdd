// The winner-take-all scorer on plain types: which frames enter the plane map (a pose,
// not gated), the frame fitness formula against the per-plane records, the map and its
// cloud.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "rgbdflow/quality/wta_scorer.hpp"

namespace rw = rgbdflow::wta;

namespace {

cv::Mat texture() {
  cv::Mat img(96, 128, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  return img;
}

// A plane n . p + d = 0 (camera frame) with samples on a 1 m x 1 m patch around
// `centre`, displaced along n by a deterministic +-1 mm pattern.
rgbdflow::Plane patch(int label, const Eigen::Vector3d& n, const Eigen::Vector3d& centre) {
  rgbdflow::Plane p;
  p.normal = n;
  p.d = -n.dot(centre);
  p.centroid = centre;
  p.label = label;
  p.inliers = 400;
  p.area_m2 = 1.0;
  p.rms_m = 0.001;
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const double e = ((i + j) % 2 ? 1 : -1) * 0.001;
      p.samples.push_back((centre + (i / 19.0 - 0.5) * a + (j / 19.0 - 0.5) * b + e * n).cast<float>());
    }
  return p;
}

rgbdflow::Planes frame_planes() {
  rgbdflow::Planes out;
  out.planes.push_back(patch(1, Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 2)));  // facing the camera
  out.planes.push_back(patch(2, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 2)));  // a side wall
  return out;
}

}  // namespace

TEST(WtaScorer, OnlyPosedUngatedFramesEnterTheMap) {
  rw::WtaScorer scorer;
  const cv::Mat img = texture();
  const rgbdflow::Planes planes = frame_planes();
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // No pose: scored, not inserted.
  rw::ScoredFrame s = scorer.score(img, &planes, nullptr, 7);
  EXPECT_EQ(s.planes.index, 7u);
  ASSERT_EQ(s.planes.planes.size(), 2u);
  for (const auto& r : s.planes.planes) {
    EXPECT_EQ(r.map_plane, -1);
    EXPECT_DOUBLE_EQ(r.flatness, 1.0 / 0.001);
  }
  EXPECT_EQ(scorer.revision(), 0u);
  EXPECT_TRUE(scorer.plane_map().planes().empty());
  // Posed: the first frame creates the map planes, no overlap yet.
  s = scorer.score(img, &planes, &T, 8);
  EXPECT_EQ(scorer.revision(), 1u);
  EXPECT_EQ(scorer.plane_map().planes().size(), 2u);
  EXPECT_EQ(s.quality.fitness, 0.0);
  for (const auto& r : s.planes.planes) EXPECT_TRUE(r.won);
  // A gated frame (a flat grey image has no sharpness) stays out even with a pose.
  rw::GateOptions gate;
  gate.min_sharpness = 0.5;
  rw::WtaScorer strict({}, gate);
  s = strict.score(cv::Mat(96, 128, CV_8UC3, cv::Scalar::all(128)), &planes, &T, 9);
  EXPECT_TRUE(s.quality.gated);
  EXPECT_EQ(strict.revision(), 0u);
  EXPECT_TRUE(strict.plane_map().planes().empty());
}

TEST(WtaScorer, FrameFitnessIsOverlapOverTheOverlapWeightedError) {
  rw::WtaScorer scorer;
  const cv::Mat img = texture();
  const rgbdflow::Planes planes = frame_planes();
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  scorer.score(img, &planes, &T, 0);
  // The same planes seen again from a camera 5 cm to the side: both match.
  Eigen::Isometry3d T1 = Eigen::Isometry3d::Identity();
  T1.translation() = Eigen::Vector3d(0, 0.05, 0);
  rgbdflow::Planes moved = planes;
  for (auto& p : moved.planes) {
    p.d = p.d + p.normal.dot(T1.translation());
    for (auto& x : p.samples) x -= T1.translation().cast<float>();
  }
  const rw::ScoredFrame s = scorer.score(img, &moved, &T1, 1);
  double overlap = 0, overlap_sq = 0;
  for (const auto& r : s.planes.planes) {
    ASSERT_GE(r.map_plane, 0);
    EXPECT_GT(r.overlap_m2, 0.5);
    EXPECT_NEAR(r.map_rms_m, 0.001, 2e-4);  // the +-1 mm pattern about the map plane
    overlap += r.overlap_m2;
    overlap_sq += r.overlap_m2 * r.map_rms_m * r.map_rms_m;
  }
  EXPECT_DOUBLE_EQ(s.quality.fitness, overlap / std::sqrt(overlap_sq / overlap));
  EXPECT_EQ(scorer.revision(), 2u);
}

TEST(WtaScorer, MapAndCloudHoldTheOccupiedCells) {
  rw::WtaScorer scorer;
  const rgbdflow::Planes planes = frame_planes();
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  scorer.score(texture(), &planes, &T, 3);
  const rgbdflow::PlaneMap m = scorer.map();
  EXPECT_EQ(m.revision, 1u);
  EXPECT_EQ(m.cell_m, rw::WtaScorer().plane_map().options().cell_m);
  ASSERT_EQ(m.planes.size(), 2u);
  std::size_t cells = 0;
  for (const auto& p : m.planes) {
    EXPECT_EQ(p.source_index, 3u);
    EXPECT_NEAR(p.area_m2, static_cast<double>(p.cells.size()) * m.cell_m * m.cell_m, 1e-12);
    for (const auto& x : p.cells) EXPECT_NEAR(p.normal.dot(x.cast<double>()) + p.d, 0.0, 1e-5);
    cells += p.cells.size();
  }
  const rgbdflow::PointCloud cloud = scorer.map_cloud();
  ASSERT_EQ(cloud.points.size(), cells);
  ASSERT_EQ(cloud.normals.size(), cells);
  ASSERT_EQ(cloud.colors.size(), cells);
  // One colour per plane, different between the two planes.
  EXPECT_EQ(cloud.colors.front(), cloud.colors[m.planes[0].cells.size() - 1]);
  EXPECT_NE(cloud.colors.front(), cloud.colors.back());
}
