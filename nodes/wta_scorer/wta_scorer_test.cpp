// The wta_scorer node through the real plugin (rgbdflow::Harness) on synthetic room
// frames; the planes are extracted as the planes node does (rgbdflow_planes).
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_extraction.hpp"
#include "room_frames.hpp"

using rgbdflow::Harness;
using rgbdflow::test::camera_header;
using rgbdflow::test::room_frames;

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
  for (std::size_t i = 0; i < frames.size(); ++i) h.push("frame", frames[i], camera_header(i));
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

TEST(WtaScorerNode, BuildsTheWtaPlaneMapFromPlanesAndPoses) {
  const auto frames = room_frames(4, 5);
  Harness h("wta_scorer");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    rgbdflow::PoseStamped p;
    p.T_world_camera = *frames[i].T_world_camera_gt;
    p.stamp_s = frames[i].stamp_s;
    h.push("frame", frames[i], camera_header(i));
    h.push("planes", rgbdflow::planes::frame_planes(frames[i], {}), camera_header(i));  // as the planes node
    h.push("pose", p, camera_header(i));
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

TEST(WtaScorerNode, MapEveryEmitsTheMapWhileItGrows) {
  const auto frames = room_frames(4, 5);
  Harness h("wta_scorer", {{"map_every", std::int64_t{2}}});
  for (std::size_t i = 0; i < frames.size(); ++i) {
    rgbdflow::PoseStamped p;
    p.T_world_camera = *frames[i].T_world_camera_gt;
    p.valid = i != 3;  // an invalid pose: the frame stays out of the map
    h.push("frame", frames[i], camera_header(i));
    h.push("planes", rgbdflow::planes::frame_planes(frames[i], {}), camera_header(i));
    h.push("pose", p, camera_header(i));
  }
  h.run();
  // Revision 2 after frame 1; frame 3 is not inserted; revision 3 at the end of stream.
  const auto maps = h.outputs<rgbdflow::PlaneMap>("map");
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0]->revision, 2u);
  EXPECT_EQ(maps[1]->revision, 3u);
  EXPECT_LE(maps[0]->planes.size(), maps[1]->planes.size());
  const auto pq = h.outputs<rgbdflow::PlaneQualities>("plane_quality");
  ASSERT_EQ(pq.size(), 4u);
  for (const auto& r : pq[3]->planes) EXPECT_EQ(r.map_plane, -1);
}
