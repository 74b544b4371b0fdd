// The plane_boundary node through the real plugin (rgbdflow::Harness) on a synthetic
// room frame; the planes are extracted as the planes node does (rgbdflow_planes).
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_extraction.hpp"
#include "rgbdflow/synthetic/source.hpp"

using rgbdflow::Harness;
using rgbdflow::Header;
namespace rs = rgbdflow::synth;

namespace {

// Room frames i = 0, 10, ...: colour, noisy depth, exact pose.
std::vector<rgbdflow::RgbdFrame> room_frames(int n, int step = 10) {
  rs::Source source(rs::SourceOptions{});  // the room, as the synthetic_rgbd node renders it
  std::vector<rgbdflow::RgbdFrame> out;
  for (int k = 0; k < n; ++k) out.push_back(source.render(k * step).frame);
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

TEST(PlaneBoundaryNode, EmitsRefinedBoundariesOnThePlanes) {
  const auto frames = room_frames(1);
  const rgbdflow::Planes pl = rgbdflow::planes::frame_planes(frames[0], {});  // as the planes node
  Harness h("plane_boundary");
  h.push("frame", frames[0], hdr(0));
  h.push("planes", pl, hdr(0));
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
  h.push("frame", frames[0], hdr(0));
  h.push("planes", pl, hdr(0));
  h.run();
  const auto out = h.outputs<rgbdflow::PlaneBoundaries>("boundaries");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0]->boundaries.empty());
  EXPECT_EQ(out[0]->index, frames[0].index);
}
