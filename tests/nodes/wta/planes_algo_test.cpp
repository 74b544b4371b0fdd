// AHC plane extraction, plane motion and the WTA plane map on synthetic depth with
// exact ground truth (the synthetic room's faces).
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "planes/algo/plane_extraction.hpp"
#include "planes/algo/plane_fit.hpp"
#include "planes/algo/plane_motion.hpp"
#include "planes/algo/wta_plane_map.hpp"
#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/synthetic/scene.hpp"

namespace rp = rgbdflow::planes;
namespace rs = rgbdflow::synth;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct TrueFrame {
  cv::Mat depth, face_ids;
  Eigen::Isometry3d T_world_camera;
};

TrueFrame render_exact(const rs::Sequence& seq, int i) {
  static const rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  static rs::Renderer r(so);
  TrueFrame f;
  f.T_world_camera = seq.T_world_camera(i);
  f.depth = r.exact_depth(seq.scene_at(i), so.depth_camera, f.T_world_camera, &f.face_ids);
  f.depth.setTo(0, f.depth > 4.0);
  return f;
}

// Face plane in the camera frame, normal towards the camera.
void face_plane_camera(const rs::Face& face, const Eigen::Isometry3d& T_wc, Eigen::Vector3d& n, double& d) {
  const Eigen::Vector3d nw = face.normal;
  const double dw = -nw.dot(face.center);
  n = T_wc.linear().transpose() * nw;
  d = nw.dot(T_wc.translation()) + dw;
  if (d < 0) n = -n, d = -d;
}

}  // namespace

TEST(Planes, RecoversRoomPlanesFromExactDepthWithin1mmAnd0p1deg) {
  rs::SequenceOptions qo;
  rs::Sequence seq(qo);
  const rgbdflow::PinholeCamera cam = rs::default_sensor(rs::SceneKind::kRoom).depth_camera;
  int checked = 0;
  for (int i : {0, 60, 130, 200}) {
    const TrueFrame f = render_exact(seq, i);
    const rs::Scene scene = seq.scene_at(i);
    // Noise-free depth: the plane RMS threshold models no sensor noise, so posters and
    // boards 1-2 cm in front of a wall stay planes of their own.
    rp::ExtractOptions eo;
    eo.rms_c0_m = 0.0005;
    eo.rms_c2 = 0.0;
    rp::ExtractResult r = rp::extract_planes(f.depth, {cam.fx, cam.fy, cam.cx, cam.cy}, eo);
    ASSERT_GE(r.planes.size(), 3u) << "frame " << i << ": " << r.blocks_planar << " of " << r.blocks_total
                                   << " cells planar, " << r.merges << " merges";
    for (std::size_t k = 0; k < r.planes.size(); ++k) {
      std::map<int, int> votes;
      for (int v = 0; v < f.depth.rows; ++v)
        for (int u = 0; u < f.depth.cols; ++u)
          if (r.labels.at<std::uint16_t>(v, u) == k + 1) ++votes[f.face_ids.at<int>(v, u)];
      int face = -1, best = 0;
      for (auto [id, n] : votes)
        if (n > best) face = id, best = n;
      ASSERT_GE(face, 0);
      Eigen::Vector3d n;
      double d;
      face_plane_camera(scene.faces[face], f.T_world_camera, n, d);
      const auto& p = r.planes[k];
      const double ang = std::acos(std::min(1.0, n.dot(p.normal))) / kDeg;
      EXPECT_LT(ang, 0.1) << "frame " << i << " plane " << k << " face " << face;
      EXPECT_LT(std::abs(d - p.d), 0.001) << "frame " << i << " plane " << k << " face " << face;
      // All of its pixels lie on that face's plane (the plane absorbed no other surface).
      EXPECT_LT(p.rms_m, 0.001);
      ++checked;
    }
  }
  EXPECT_GE(checked, 12);
}

TEST(Planes, NoisyDepthStillGivesPlanesWithRmsNearTheNoise) {
  rs::SequenceOptions qo;
  rs::Sequence seq(qo);
  rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  rs::Renderer r(so);
  const auto fr = r.render(seq.scene_at(30), seq.T_world_camera(30), 30);
  rp::ExtractResult e = rp::extract_planes(
      fr.depth, {so.depth_camera.fx, so.depth_camera.fy, so.depth_camera.cx, so.depth_camera.cy}, {});
  ASSERT_GE(e.planes.size(), 3u);
  for (const auto& p : e.planes) {
    EXPECT_GT(p.rms_m, 0.0005);
    EXPECT_LT(p.rms_m, 0.02);
  }
}

TEST(Flatness, NoisyPlaneRanksBelowCleanOne) {
  std::vector<Eigen::Vector3d> clean, noisy;
  std::uint64_t s = 7;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const Eigen::Vector3d p(0.02 * i, 0.02 * j, 2.0 + 0.1 * 0.02 * i);
      clean.push_back(p + Eigen::Vector3d(0, 0, 0.001 * (rs::hash_uniform(s, i, j) - 0.5)));
      noisy.push_back(p + Eigen::Vector3d(0, 0, 0.01 * (rs::hash_uniform(s + 1, i, j) - 0.5)));
    }
  const auto fc = rp::fit_plane(clean), fn = rp::fit_plane(noisy);
  const double area = 0.8 * 0.8;
  const double flat_c = rp::flatness(area, rp::plane_rms(clean, fc.normal, fc.d));
  const double flat_n = rp::flatness(area, rp::plane_rms(noisy, fn.normal, fn.d));
  EXPECT_GT(flat_c, 5 * flat_n);
}

TEST(PlaneMotion, RecoversKnownMotionFromThreePlanesExactly) {
  std::vector<rp::PlaneObservation> cur = {
      {Eigen::Vector3d(0, 0, -1), 2.0, Eigen::Vector3d::Zero(), 1},
      {Eigen::Vector3d(1, 0.2, -0.3).normalized(), 1.5, Eigen::Vector3d::Zero(), 1},
      {Eigen::Vector3d(-0.1, -1, -0.2).normalized(), 1.2, Eigen::Vector3d::Zero(), 1}};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.04, -0.02, 0.03);
  std::vector<rp::PlaneObservation> ref;
  for (const auto& c : cur) {
    rp::PlaneObservation o = c;
    o.normal = T.linear() * c.normal;
    o.d = c.d - o.normal.dot(T.translation());
    ref.push_back(o);
  }
  rp::MotionResult m = rp::estimate_plane_motion(ref, cur, Eigen::Isometry3d::Identity(), {});
  ASSERT_TRUE(m.valid) << m.status;
  EXPECT_EQ(m.matches.size(), 3u);
  EXPECT_LT((m.T_ref_cur.matrix() - T.matrix()).norm(), 1e-9);
  // Two planes are not enough; parallel normals are degenerate.
  auto two = rp::motion_from_planes(ref, cur, {{0, 0}, {1, 1}}, {});
  EXPECT_FALSE(two.valid);
  std::vector<rp::PlaneObservation> par = {cur[0], cur[0], cur[1]};
  par[1].d = 3.0;
  std::vector<rp::PlaneObservation> par_ref = par;
  EXPECT_FALSE(rp::motion_from_planes(par_ref, par, {{0, 0}, {1, 1}, {2, 2}}, {}).valid);
  // With a fourth plane, a wrong offset is over-determined and rejected by the residual.
  rp::PlaneObservation c4{Eigen::Vector3d(0.5, -0.5, -0.7).normalized(), 1.8, Eigen::Vector3d::Zero(), 1};
  rp::PlaneObservation r4 = c4;
  r4.normal = T.linear() * c4.normal;
  r4.d = c4.d - r4.normal.dot(T.translation());
  cur.push_back(c4);
  ref.push_back(r4);
  const std::vector<std::pair<int, int>> all = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  EXPECT_TRUE(rp::motion_from_planes(ref, cur, all, {}).valid);
  // A wrong offset on one of four planes is over-determined: pruned, the motion stays exact.
  std::vector<rp::PlaneObservation> bad = ref;
  bad[3].d += 0.1;
  const auto rb = rp::motion_from_planes(bad, cur, all, {});
  ASSERT_TRUE(rb.valid) << rb.status;
  EXPECT_EQ(rb.matches.size(), 3u);
  EXPECT_LT((rb.T_ref_cur.matrix() - T.matrix()).norm(), 1e-9);
  // Without pruning the residual rejects it.
  rp::MotionOptions np;
  np.prune_matches = false;
  const auto rn = rp::motion_from_planes(bad, cur, all, np);
  EXPECT_FALSE(rn.valid);
  EXPECT_GT(rn.translation_residual_m, 0.02);
}

namespace {

// Points on the current planes (and off them), mapped into the reference by T, with
// `outliers` of them displaced by 0.2-0.5 m.
std::vector<rp::PointMatch> points_on(const std::vector<rp::PlaneObservation>& cur,
                                      const Eigen::Isometry3d& T, int per_plane, int outliers) {
  std::vector<rp::PointMatch> pts;
  std::uint64_t s = 11;
  for (std::size_t k = 0; k < cur.size(); ++k) {
    const Eigen::Vector3d n = cur[k].normal;
    const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
    for (int i = 0; i < per_plane; ++i) {
      const Eigen::Vector3d p = -cur[k].d * n + (rs::hash_uniform(s, k, i) - 0.5) * 1.5 * a +
                                (rs::hash_uniform(s + 1, k, i) - 0.5) * 1.5 * b;
      pts.push_back({T * p, p});
    }
  }
  for (int i = 0; i < outliers; ++i)
    pts[static_cast<std::size_t>(i) * 3].ref +=
        Eigen::Vector3d(0.2 + 0.3 * rs::hash_uniform(s + 2, i, 0), 0.1, -0.2);
  return pts;
}

std::vector<rp::PlaneObservation> moved(const std::vector<rp::PlaneObservation>& cur,
                                        const Eigen::Isometry3d& T) {
  std::vector<rp::PlaneObservation> ref;
  for (const auto& c : cur) {
    rp::PlaneObservation o = c;
    o.normal = T.linear() * c.normal;
    o.d = c.d - o.normal.dot(T.translation());
    o.centroid = T * c.centroid;
    ref.push_back(o);
  }
  return ref;
}

}  // namespace

TEST(PlaneMotion, PointFallbackRecoversMotionWithOnlyTwoOrOnePlane) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.04, Eigen::Vector3d(-0.2, 1, 0.4).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.03, 0.015, 0.05);
  // Floor and one wall: the translation along their intersection line is unobserved.
  const std::vector<rp::PlaneObservation> cur = {
      {Eigen::Vector3d(0, -0.9, -0.3).normalized(), 1.2, Eigen::Vector3d(0.2, 1.0, 2.5), 1},
      {Eigen::Vector3d(-1, 0.05, -0.2).normalized(), 1.4, Eigen::Vector3d(1.3, 0.1, 2.0), 1}};
  const auto ref = moved(cur, T);
  const std::vector<std::pair<int, int>> m2 = {{0, 0}, {1, 1}};
  EXPECT_FALSE(rp::motion_from_planes(ref, cur, m2, {}).valid);  // planes alone cannot
  const auto pts = points_on(cur, T, 20, 8);                     // 40 points, 8 of them wrong
  const auto r2 = rp::motion_from_planes(ref, cur, m2, {}, nullptr, &pts);
  ASSERT_TRUE(r2.valid) << r2.status;
  EXPECT_EQ(r2.point_dof, 1);
  EXPECT_EQ(r2.point_inliers, 32);
  EXPECT_LT((r2.T_ref_cur.matrix() - T.matrix()).norm(), 1e-9);
  // One plane: everything from the points (coplanar points still fix the motion).
  const std::vector<rp::PlaneObservation> cur1 = {cur[0]}, ref1 = {ref[0]};
  const auto pts1 = points_on(cur1, T, 30, 6);
  const auto r1 = rp::motion_from_planes(ref1, cur1, {{0, 0}}, {}, nullptr, &pts1);
  ASSERT_TRUE(r1.valid) << r1.status;
  EXPECT_EQ(r1.point_dof, 6);
  EXPECT_EQ(r1.point_inliers, 24);
  EXPECT_LT((r1.T_ref_cur.matrix() - T.matrix()).norm(), 1e-9);
  // Mostly wrong points are rejected, not believed.
  auto junk = pts1;
  for (std::size_t i = 0; i < junk.size(); ++i)
    junk[i].ref += Eigen::Vector3d(0.05 * static_cast<double>(i % 7), 0.04 * static_cast<double>(i % 5), 0);
  EXPECT_FALSE(rp::motion_from_planes(ref1, cur1, {{0, 0}}, {}, nullptr, &junk).valid);
  // No plane matched at all (a fast turn): the points alone, and no crash without them.
  const auto r0 = rp::motion_from_planes(ref1, cur1, {}, {}, nullptr, &pts1);
  ASSERT_TRUE(r0.valid) << r0.status;
  EXPECT_LT((r0.T_ref_cur.matrix() - T.matrix()).norm(), 1e-9);
  EXPECT_FALSE(rp::motion_from_planes(ref1, cur1, {}, {}).valid);
}

TEST(WtaPlaneMap, FlattestObservationWinsAndOthersAreNotAveraged) {
  rp::WtaPlaneMap map;
  auto grid = [](double z) {
    std::vector<Eigen::Vector3f> s;
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) s.emplace_back(0.05f * i, 0.05f * j, static_cast<float>(z));
    return s;
  };
  // Floor z = 0 (n up, d = 0), a rough observation first, then a flat one 1 cm off, then rough again.
  rp::WorldPlaneObservation rough{Eigen::Vector3d::UnitZ(), 0.0, 10.0, 0.01, 1, grid(0.0)};
  rp::WorldPlaneObservation flat{Eigen::Vector3d::UnitZ(), -0.01, 100.0, 0.001, 2, grid(0.01)};
  rp::WorldPlaneObservation rough2{Eigen::Vector3d::UnitZ(), 0.02, 20.0, 0.005, 3, grid(-0.02)};
  auto r1 = map.insert(rough);
  EXPECT_FALSE(r1.matched);
  auto r2 = map.insert(flat);
  EXPECT_TRUE(r2.matched);
  EXPECT_TRUE(r2.won);
  EXPECT_NEAR(r2.map_rms_m, 0.01, 1e-6);
  EXPECT_GT(r2.overlap_m2, 0.5);
  auto r3 = map.insert(rough2);
  EXPECT_TRUE(r3.matched);
  EXPECT_FALSE(r3.won);
  ASSERT_EQ(map.planes().size(), 1u);
  EXPECT_DOUBLE_EQ(map.planes()[0].d, -0.01);  // the flat one, not an average
  EXPECT_EQ(map.planes()[0].source_index, 2u);
  EXPECT_EQ(map.planes()[0].observations, 3);
  // A wall far away is a new plane.
  rp::WorldPlaneObservation wall{Eigen::Vector3d::UnitX(), -3.0, 50.0, 0.002, 4, {}};
  for (int i = 0; i < 10; ++i) wall.samples.emplace_back(3.0f, 0.1f * i, 1.0f);
  EXPECT_FALSE(map.insert(wall).matched);
  EXPECT_EQ(map.planes().size(), 2u);
}
