// The planes node through the real plugin (rgbdflow::Harness) on synthetic room frames.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "room_frames.hpp"

using rgbdflow::Harness;
using rgbdflow::test::camera_header;
using rgbdflow::test::room_frames;

TEST(PlanesNode, EmitsPlanesWithLabelImage) {
  const auto frames = room_frames(2);
  Harness h("planes");
  for (std::size_t i = 0; i < frames.size(); ++i) h.push("frame", frames[i], camera_header(i));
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

TEST(PlanesNode, ParametersReachTheExtraction) {
  // A plane needs more pixels than the frame has: nothing is emitted but an empty Planes.
  const auto frames = room_frames(1);
  Harness h("planes", {{"min_inliers", std::int64_t{640 * 480 + 1}}, {"sample_stride_px", std::int64_t{8}}});
  h.push("frame", frames[0], camera_header(0));
  h.run();
  const auto out = h.outputs<rgbdflow::Planes>("planes");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0]->planes.empty());
  EXPECT_EQ(out[0]->sample_stride_px, 8);
  EXPECT_EQ(cv::countNonZero(out[0]->labels), 0);
  EXPECT_TRUE(h.warnings().empty());  // "no plane found" is not a warning
}
