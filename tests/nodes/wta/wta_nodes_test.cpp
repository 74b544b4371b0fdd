// Node tests of the winner-take-all area through the real plugins (rgbdflow::Harness).
#include <memory>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/render.hpp"

using rgbdflow::Harness;
using rgbdflow::Header;
namespace rs = rgbdflow::synth;

namespace {

rgbdflow::PinholeCamera pinhole(const rgbdflow::PinholeCamera& c) {
  return {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
}

// Room frames i = 0, 10, ...: colour, noisy depth, exact pose.
std::vector<rgbdflow::RgbdFrame> room_frames(int n, int step = 10) {
  rs::Sequence seq(rs::SequenceOptions{});
  rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  rs::Renderer r(so);
  std::vector<rgbdflow::RgbdFrame> out;
  for (int k = 0; k < n; ++k) {
    const int i = k * step;
    auto f = r.render(seq.scene_at(i), seq.T_world_camera(i), i);
    rgbdflow::RgbdFrame fr;
    fr.color = f.color;
    fr.depth = f.depth;
    fr.color_camera = pinhole(so.color_camera);
    fr.depth_camera = pinhole(so.depth_camera);
    fr.T_color_depth = so.T_color_depth;
    fr.T_world_camera_gt = seq.T_world_camera(i);
    fr.index = static_cast<std::uint64_t>(i);
    fr.stamp_s = i / 30.0;
    out.push_back(fr);
  }
  return out;
}

Header hdr(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33333333;
  h.frame_id = "camera";
  return h;
}

}  // namespace

TEST(PlanesNode, EmitsPlanesWithLabelImage) {
  const auto frames = room_frames(2);
  Harness h("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) h.push("frame", frames[i], hdr(i));
  h.run();
  const auto out = h.outputs<rgbdflow::Planes>("planes");
  ASSERT_EQ(out.size(), 2u);
  for (const auto& p : out) {
    ASSERT_GE(p->planes.size(), 3u);
    EXPECT_EQ(p->labels.type(), CV_16UC1);
    EXPECT_EQ(p->labels.size(), frames[0].depth.size());
    std::int64_t labelled = cv::countNonZero(p->labels);
    std::int64_t sum = 0;
    for (const auto& pl : p->planes) {
      sum += pl.inliers;
      EXPECT_NEAR(pl.normal.norm(), 1.0, 1e-9);
      EXPECT_GT(pl.d, 0.0);  // faces the camera
      EXPECT_GT(pl.area_m2, 0.0);
      EXPECT_FALSE(pl.samples.empty());
    }
    EXPECT_EQ(labelled, sum);
  }
}

TEST(WtaScorerNode, GatesBlurredFramesAndPassesTheOthersOn) {
  auto frames = room_frames(6);
  // Frames 2 and 4 get a 9 px horizontal motion blur.
  for (int i : {2, 4}) {
    cv::Mat k = cv::Mat::ones(1, 9, CV_32F) / 9.0;
    cv::Mat b;
    cv::filter2D(frames[i].color, b, -1, k);
    frames[i].color = b;
  }
  Harness h("wta_scorer", {{"min_sharpness_ratio", 0.85}});
  for (std::size_t i = 0; i < frames.size(); ++i) h.push("frame", frames[i], hdr(i));
  h.run();
  const auto q = h.outputs<rgbdflow::Quality>("quality");
  ASSERT_EQ(q.size(), 6u);
  for (int i : {0, 1, 3, 5}) EXPECT_FALSE(q[i]->gated) << i << ": " << q[i]->status;
  for (int i : {2, 4}) {
    EXPECT_TRUE(q[i]->gated) << i;
    EXPECT_LT(q[i]->sharpness, q[i - 1]->sharpness);
    EXPECT_LT(q[i]->score, q[i - 1]->score);
  }
  const auto& passed = h.packets("frame");
  ASSERT_EQ(passed.size(), 4u);
  EXPECT_EQ(passed[2].header().seq, 3u);
}

TEST(WtaScorerNode, FlatnessGatesTheNoisyDepthFramesOfTheSyntheticRoom) {
  // As in examples/wta_plane_mapping.yaml, but depth sigma x2 on the noisy frames (planes
  // survive; only their error tells), sharp colour everywhere.
  Harness cam("synthetic_rgbd", {{"scene", std::string("room")},
                                 {"frames", std::int64_t{16}},
                                 {"noisy_share", 0.3},
                                 {"noisy_scale", 2.0},
                                 {"seed", std::int64_t{3}}});
  cam.run();
  const auto frames = cam.outputs<rgbdflow::RgbdFrame>("frame");
  const auto truth = cam.outputs<rgbdflow::SyntheticTruth>("truth");
  ASSERT_EQ(frames.size(), 16u);
  ASSERT_EQ(truth.size(), 16u);
  Harness planes("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) planes.push("frame", frames[i], hdr(i));
  planes.run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  Harness h("wta_scorer", {{"min_flatness_ratio", 0.7}});
  for (std::size_t i = 0; i < frames.size(); ++i) {
    h.push("frame", frames[i], hdr(i));
    h.push("planes", pl[i], hdr(i));
  }
  h.run();
  const auto q = h.outputs<rgbdflow::Quality>("quality");
  ASSERT_EQ(q.size(), frames.size());
  int noisy = 0;
  for (std::size_t i = 1; i < q.size(); ++i) {  // frame 0 has no running median yet
    const bool is_noisy = truth[i]->noise_scale > 1;
    noisy += is_noisy ? 1 : 0;
    EXPECT_EQ(q[i]->gated, is_noisy) << "frame " << i << ": flatness " << q[i]->flatness << ", "
                                     << q[i]->status;
  }
  EXPECT_GE(noisy, 2);
  EXPECT_EQ(h.packets("frame").size(), frames.size() - static_cast<std::size_t>(noisy));
}

TEST(WtaScorerNode, BuildsTheWtaPlaneMapFromPlanesAndPoses) {
  const auto frames = room_frames(4, 5);
  Harness planes("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) planes.push("frame", frames[i], hdr(i));
  planes.run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  ASSERT_EQ(pl.size(), frames.size());
  Harness h("wta_scorer");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    rgbdflow::PoseStamped p;
    p.T_world_camera = *frames[i].T_world_camera_gt;
    p.stamp_s = frames[i].stamp_s;
    h.push("frame", frames[i], hdr(i));
    h.push("planes", pl[i], hdr(i));
    h.push("pose", p, hdr(i));
  }
  h.run();
  const auto q = h.outputs<rgbdflow::Quality>("quality");
  ASSERT_EQ(q.size(), frames.size());
  EXPECT_GT(q[0]->flatness, 0.0);
  EXPECT_EQ(q[0]->fitness, 0.0);  // the map is empty before the first frame
  EXPECT_GT(q[1]->fitness, 0.0);  // later frames overlap the map
  const auto pq = h.outputs<rgbdflow::PlaneQualities>("plane_quality");
  ASSERT_EQ(pq.size(), frames.size());
  int matched = 0;
  for (const auto& r : pq[3]->planes) matched += r.map_plane >= 0 ? 1 : 0;
  EXPECT_GE(matched, 3);
  const auto maps = h.outputs<rgbdflow::PlaneMap>("map");
  ASSERT_EQ(maps.size(), 1u);
  // The room's floor (z = 0, normal up) is in the map within 1 cm.
  bool floor = false;
  for (const auto& mp : maps[0]->planes)
    if (mp.normal.z() > 0.99 && std::abs(mp.d) < 0.01 && mp.area_m2 > 0.5) floor = true;
  EXPECT_TRUE(floor);
  EXPECT_EQ(h.outputs<rgbdflow::PointCloud>("map_cloud").size(), 1u);
}

TEST(PlaneOdometryNode, TracksRoomFramesAgainstGroundTruth) {
  const auto frames = room_frames(12, 2);
  Harness planes("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) planes.push("frame", frames[i], hdr(i));
  planes.run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  Harness h("plane_odometry");
  for (std::size_t i = 0; i < pl.size(); ++i) h.push("planes", pl[i], hdr(i));
  h.run();
  const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
  ASSERT_EQ(poses.size(), frames.size());
  const Eigen::Isometry3d T0 = *frames[0].T_world_camera_gt;
  int valid = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i]->valid) continue;
    ++valid;
    // Ground truth relative to the first camera (the odometry's world).
    const Eigen::Isometry3d gt = T0.inverse() * *frames[i].T_world_camera_gt;
    const Eigen::Isometry3d err = gt.inverse() * poses[i]->T_world_camera;
    EXPECT_LT(err.translation().norm(), 0.05) << "frame " << i;  // drift over a 0.6 m path
    EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / M_PI, 1.0) << "frame " << i;
  }
  EXPECT_GE(valid, 8);
  EXPECT_EQ(h.outputs<rgbdflow::RelativePose>("relative").size(), frames.size());
}

TEST(PlaneOdometryNode, GatedFramesAreNotTracked) {
  const auto frames = room_frames(3, 2);
  Harness planes("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) planes.push("frame", frames[i], hdr(i));
  planes.run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  Harness h("plane_odometry");
  for (std::size_t i = 0; i < pl.size(); ++i) {
    rgbdflow::Quality q;
    q.gated = i == 1;
    q.status = q.gated ? "test" : "";
    h.push("planes", pl[i], hdr(i));
    h.push("quality", q, hdr(i));
  }
  h.run();
  const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_TRUE(poses[0]->valid);
  EXPECT_FALSE(poses[1]->valid);
  EXPECT_NE(poses[1]->status.find("gated"), std::string::npos);
}

namespace {

// Keeps only `keep` planes of a frame (the largest, then the largest whose normal is
// more than 30 deg from those kept): the other pixels become unlabelled.
rgbdflow::Planes only_planes(const rgbdflow::Planes& in, std::size_t keep) {
  rgbdflow::Planes out = in;
  out.planes.clear();
  out.labels = cv::Mat(in.labels.size(), CV_16UC1, cv::Scalar(0));  // new buffer: in.labels is shared
  for (const auto& p : in.planes) {
    if (out.planes.size() >= keep) break;
    bool independent = true;
    for (const auto& q : out.planes) independent = independent && std::abs(p.normal.dot(q.normal)) < 0.866;
    if (!independent) continue;
    rgbdflow::Plane q = p;
    q.label = static_cast<int>(out.planes.size() + 1);
    out.labels.setTo(q.label, in.labels == p.label);
    out.planes.push_back(q);
  }
  return out;
}

}  // namespace

TEST(PlaneOdometryNode, SiftPointsOnThePlanesRecoverMotionWithOnlyOneOrTwoPlanes) {
  std::unique_ptr<Harness> sift;
  try {
    sift = std::make_unique<Harness>("sift");
  } catch (const rgbdflow::PluginError& e) {  // a build restricted by RGBDFLOW_NODES
    GTEST_SKIP() << "the sift node is not built: " << e.what();
  }
  const auto frames = room_frames(4, 2);
  Harness planes("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    planes.push("frame", frames[i], hdr(i));
    sift->push("frame", frames[i], hdr(i));
  }
  planes.run();
  sift->run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  const auto ft = sift->outputs<rgbdflow::Features>("features");
  ASSERT_EQ(pl.size(), frames.size());
  ASSERT_EQ(ft.size(), frames.size());
  const Eigen::Isometry3d T0 = *frames[0].T_world_camera_gt;
  for (std::size_t keep : {2u, 1u}) {
    for (bool with_points : {false, true}) {
      Harness h("plane_odometry", {{"prior_weight", 0.0}});  // no constant-velocity axis: points or nothing
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const rgbdflow::Planes few = only_planes(*pl[i], keep);
        ASSERT_EQ(few.planes.size(), keep);
        h.push("planes", few, hdr(i));
        if (with_points) h.push("features", ft[i], hdr(i));
      }
      h.run();
      const auto poses = h.outputs<rgbdflow::PoseStamped>("pose");
      ASSERT_EQ(poses.size(), frames.size());
      for (std::size_t i = 1; i < poses.size(); ++i) {
        if (!with_points) {  // 1-2 planes alone cannot fix the motion
          EXPECT_FALSE(poses[i]->valid) << keep << " planes, frame " << i;
          continue;
        }
        ASSERT_TRUE(poses[i]->valid) << keep << " planes, frame " << i << ": " << poses[i]->status;
        const Eigen::Isometry3d gt = T0.inverse() * *frames[i].T_world_camera_gt;
        const Eigen::Isometry3d err = gt.inverse() * poses[i]->T_world_camera;
        EXPECT_LT(err.translation().norm(), 0.002) << keep << " planes, frame " << i;  // 46 mm per step
        EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / M_PI, 0.1)
            << keep << " planes, frame " << i;
      }
    }
  }
}

TEST(PlaneBoundaryNode, EmitsRefinedBoundariesOnThePlanes) {
  const auto frames = room_frames(1);
  Harness planes("planes");
  planes.push("frame", frames[0], hdr(0));
  planes.run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  ASSERT_EQ(pl.size(), 1u);
  Harness h("plane_boundary");
  h.push("frame", frames[0], hdr(0));
  h.push("planes", pl[0], hdr(0));
  h.run();
  const auto out = h.outputs<rgbdflow::PlaneBoundaries>("boundaries");
  ASSERT_EQ(out.size(), 1u);
  ASSERT_GE(out[0]->boundaries.size(), 3u);
  int matched = 0;
  for (const auto& b : out[0]->boundaries) {
    ASSERT_EQ(b.points.size(), b.color_px.size());
    ASSERT_EQ(b.edge_matched.size(), b.points.size());
    const auto& p = pl[0]->planes[b.label - 1];
    for (const auto& X : b.points) EXPECT_NEAR(p.normal.dot(X) + p.d, 0.0, 1e-6);  // lifted onto the plane
    for (bool m : b.edge_matched) matched += m ? 1 : 0;
  }
  EXPECT_GT(matched, 5);
}
