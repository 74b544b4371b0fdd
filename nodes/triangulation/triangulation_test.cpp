// The triangulation node through its plugin: tie points of ray-cast keyframe pairs with
// known motion (inputs from the five_point algorithm) lie on the true planes.
#include <gtest/gtest.h>

#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/keyframe_motion.hpp"
#include "rgbdflow/sfm/testing/colour_frames.hpp"

namespace rgbdflow {
namespace {

TEST(TriangulationNode, PairsSfmPointsWithDepthOnTheTruePlanes) {
  const auto frames = colour::testing::render(7);
  const auto matches = colour::testing::matches_of(colour::testing::features_of(frames), 3);
  for (const std::string mode : {"pair", "chained"}) {
    Harness h("triangulation", {{"sfm_frame", mode}});
    for (const auto& m : matches) {
      auto r = colour::estimate_keyframe_motion(*m, std::nullopt, {}, {}, {});
      Header hd;
      hd.seq = m->cur_seq;
      h.push("inliers", std::move(r.inliers), hd);
      h.push("pose", std::move(r.pose), hd);
    }
    h.run();
    const auto tps = h.outputs<TiePoints>("tie_points");
    ASSERT_EQ(tps.size(), 2u) << mode;  // keyframe pairs (0,3) and (3,6) only
    ASSERT_EQ(h.outputs<PointCloud>("cloud").size(), 2u);
    for (const auto& tp : tps) {
      ASSERT_EQ(tp->sfm.size(), tp->depth.size());
      EXPECT_GT(tp->sfm.size(), 100u);
      const auto& ref = frames.at(tp->ref_seq);
      int on_plane = 0;  // depth points lie on the true planes (z = 2 or 4 in the world)
      for (const auto& X : tp->depth) {
        const double z = (*ref.T_world_camera_gt * X).z();
        on_plane += std::min(std::abs(z - 2.0), std::abs(z - 4.0)) < 0.005;
      }
      EXPECT_GT(on_plane, 0.98 * tp->depth.size()) << mode;
      EXPECT_EQ(tp->sfm_frame, mode == "pair" ? "sfm/" + std::to_string(tp->ref_seq) : std::string("sfm/0"));
    }
    if (mode == "chained") {  // one scale over the chain: |t(0->6)| / |t(0->3)| as in the truth
      const double truth = colour::testing::colour_truth(frames, 0, 6).translation().norm() /
                           colour::testing::colour_truth(frames, 0, 3).translation().norm();
      EXPECT_NEAR(tps[1]->T_sfm_cur.translation().norm() / tps[0]->T_sfm_cur.translation().norm(), truth,
                  0.02 * truth);
    }
  }
}

}  // namespace
}  // namespace rgbdflow
