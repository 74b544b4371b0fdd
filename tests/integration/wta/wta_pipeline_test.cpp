// The winner-take-all nodes together through the real plugins (rgbdflow::Harness, one
// node's outputs fed to the next): synthetic_rgbd -> planes -> wta_scorer (the flatness
// gate on the renderer's noisy frames) and sift + planes -> plane_odometry (the point
// fallback with one or two planes). One node at a time: nodes/<type>/<type>_test.cpp.
#include <memory>

#include <gtest/gtest.h>

#include "rgbdflow/graph/error.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "room_frames.hpp"

using rgbdflow::Harness;
using rgbdflow::test::camera_header;
using rgbdflow::test::room_frames;

TEST(WtaPipeline, FlatnessGatesTheNoisyDepthFramesOfTheSyntheticRoom) {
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
  for (std::size_t i = 0; i < frames.size(); ++i) planes.push("frame", frames[i], camera_header(i));
  planes.run();
  const auto pl = planes.outputs<rgbdflow::Planes>("planes");
  Harness h("wta_scorer", {{"min_flatness_ratio", 0.7}});
  for (std::size_t i = 0; i < frames.size(); ++i) {
    h.push("frame", frames[i], camera_header(i));
    h.push("planes", pl[i], camera_header(i));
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

TEST(WtaPipeline, SiftPointsOnThePlanesRecoverMotionWithOnlyOneOrTwoPlanes) {
  std::unique_ptr<Harness> sift;
  try {
    sift = std::make_unique<Harness>("sift");
  } catch (const rgbdflow::PluginError& e) {  // a build restricted by RGBDFLOW_NODES
    GTEST_SKIP() << "the sift node is not built: " << e.what();
  }
  const auto frames = room_frames(4, 2);
  Harness planes("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    planes.push("frame", frames[i], camera_header(i));
    sift->push("frame", frames[i], camera_header(i));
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
        h.push("planes", few, camera_header(i));
        if (with_points) h.push("features", ft[i], camera_header(i));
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
