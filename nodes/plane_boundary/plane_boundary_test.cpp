// The plane_boundary node through the real plugin (rgbdflow::Harness) on a synthetic
// room frame; the planes are extracted as the planes node does (rgbdflow_planes).
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_extraction.hpp"
#include "room_frames.hpp"

using rgbdflow::Harness;
using rgbdflow::test::camera_header;
using rgbdflow::test::room_frames;

TEST(PlaneBoundaryNode, EmitsRefinedBoundariesOnThePlanes) {
  const auto frames = room_frames(1);
  const rgbdflow::Planes pl = rgbdflow::planes::frame_planes(frames[0], {});  // as the planes node
  Harness h("plane_boundary");
  h.push("frame", frames[0], camera_header(0));
  h.push("planes", pl, camera_header(0));
  h.run();
  const auto out = h.outputs<rgbdflow::PlaneBoundaries>("boundaries");
  ASSERT_EQ(out.size(), 1u);
  ASSERT_GE(out[0]->boundaries.size(), 3u);
  int matched = 0;
  for (const auto& b : out[0]->boundaries) {
    ASSERT_EQ(b.points.size(), b.color_px.size());
    ASSERT_EQ(b.edge_matched.size(), b.points.size());
    const auto& p = pl.planes[b.label - 1];
    for (const auto& X : b.points) EXPECT_NEAR(p.normal.dot(X) + p.d, 0.0, 1e-6);  // lifted onto the plane
    for (bool m : b.edge_matched) matched += m ? 1 : 0;
  }
  EXPECT_GT(matched, 5);
}

TEST(PlaneBoundaryNode, SmallRegionsAreNotTraced) {
  const auto frames = room_frames(1);
  const rgbdflow::Planes pl = rgbdflow::planes::frame_planes(frames[0], {});
  Harness h("plane_boundary", {{"min_region_px", std::int64_t{640 * 480}}});
  h.push("frame", frames[0], camera_header(0));
  h.push("planes", pl, camera_header(0));
  h.run();
  const auto out = h.outputs<rgbdflow::PlaneBoundaries>("boundaries");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0]->boundaries.empty());
  EXPECT_EQ(out[0]->index, frames[0].index);
}
