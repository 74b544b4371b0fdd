// The pauta node through its plugin: the scale of a synthetic keyframe pair with known
// scale, and degenerate input.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/rigid/testing/synthetic_sets.hpp"

namespace rgbdflow {
namespace {

Header header(std::uint64_t seq) {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'333'333;
  h.frame_id = "camera";
  return h;
}

TEST(PautaNode, ScaleOfAKnownPair) {
  const Eigen::Isometry3d T = mapping::test::some_transform();
  const auto s = mapping::test::make_sets(400, 0.3, 1.8, T, 31);
  // Keyframe pair (0, 5), the chain's first: depth in keyframe 0's camera = the chain's
  // metric frame (no extrinsics: no frame input).
  TiePoints tp;
  tp.sfm = s.sfm;
  tp.depth = s.depth;
  tp.ref_seq = 0;
  tp.cur_seq = 5;
  tp.sfm_frame = "sfm/0";

  Harness pauta("pauta");
  pauta.push("tie_points", tp, header(5));
  pauta.run();
  const auto scales = pauta.outputs<ScaleEstimate>("scale");
  const auto windows = pauta.outputs<TiePoints>("tie_points");
  ASSERT_EQ(scales.size(), 1u);
  ASSERT_EQ(windows.size(), 1u);
  ASSERT_TRUE(scales[0]->valid) << scales[0]->status;
  EXPECT_LT(std::abs(scales[0]->scale - 1.8) / 1.8, 1e-6);
  EXPECT_EQ(pauta.packets("scale")[0].header().seq, 5u);
  EXPECT_EQ(windows[0]->depth_frame, "sfm_metric");
}

TEST(PautaNode, DegenerateInputComesBackExplained) {
  Harness pauta("pauta", {{"window", std::int64_t{1}}});
  TiePoints tp;
  tp.sfm = {{0, 0, 1}, {1, 0, 1}};
  tp.depth = tp.sfm;
  pauta.push("tie_points", tp, header(3));
  pauta.run();
  const auto scales = pauta.outputs<ScaleEstimate>("scale");
  ASSERT_EQ(scales.size(), 1u);
  EXPECT_FALSE(scales[0]->valid);
  EXPECT_NE(scales[0]->status.find("at least 3"), std::string::npos) << scales[0]->status;
  // The refusal and its reason reach the run summary as a counted warning.
  ASSERT_EQ(pauta.warnings().size(), 1u);
  EXPECT_NE(pauta.warnings()[0].find("scale refused over 1 pairs up to keyframe 0: need at least 3"),
            std::string::npos)
      << pauta.warnings()[0];
}

}  // namespace
}  // namespace rgbdflow
