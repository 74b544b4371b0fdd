// Graph tier: examples/colour_motion.yaml (synthetic_rgbd -> sift x2 -> matcher ->
// five_point -> triangulation -> ply_writer) runs in the executor on a short sequence
// and recovers the known keyframe motion (24 frames: the room sweep at ~11 cm per frame).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include <opencv2/core/utility.hpp>

#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/sfm/testing/synthetic_pair.hpp"

namespace rgbdflow {
namespace {

TEST(ColourGraph, ExampleRunsAndRecoversMotion) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string file =
      std::string(src ? src : RGBDFLOW_SOURCE_DIR_FALLBACK) + "/examples/colour_motion.yaml";
  Registry reg;
  PluginLoader loader;
  LoadOptions lo;
  lo.loader = &loader;
  lo.overrides = {"camera.frames=24", "match.keyframe_max_gap=4", "match.keyframe_share=0.05"};
  const GraphDef g = load_graph_file(file, reg, lo);

  std::mutex mu;
  std::map<std::uint64_t, std::shared_ptr<const RgbdFrame>> frames;
  std::vector<std::shared_ptr<const RelativePose>> poses;
  std::vector<std::shared_ptr<const TiePoints>> ties;
  ExecutorOptions eo;
  eo.threads = 2;
  const auto out_dir = std::filesystem::temp_directory_path() / "rgbdflow_colour_graph_test";
  std::filesystem::create_directories(out_dir);
  eo.output_dir = out_dir.string();
  eo.taps.push_back({"camera.frame", [&](const Packet& p) {
                       std::lock_guard<std::mutex> l(mu);
                       frames[p.header().seq] = p.as<RgbdFrame>();
                     }});
  eo.taps.push_back({"motion.pose", [&](const Packet& p) {
                       std::lock_guard<std::mutex> l(mu);
                       poses.push_back(p.as<RelativePose>());
                     }});
  eo.taps.push_back({"tri.tie_points", [&](const Packet& p) {
                       std::lock_guard<std::mutex> l(mu);
                       ties.push_back(p.as<TiePoints>());
                     }});
  const int cv_threads_before = cv::getNumThreads();
  cv::setNumThreads(2);
  Executor ex(g, reg, eo);
  const RunResult r = ex.run();
  // The example runs sift with `parallel: 2` and cv_threads 0 (auto): OpenCV is made
  // single-threaded so the two instances do not queue on OpenCV's shared TBB arena.
  EXPECT_EQ(cv::getNumThreads(), 1);
  cv::setNumThreads(cv_threads_before);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.error;

  ASSERT_EQ(frames.size(), 24u);
  ASSERT_EQ(poses.size(), 24u);  // one per frame: joins downstream never wait
  int valid = 0;
  for (const auto& pose : poses) {
    if (!pose->valid) continue;
    ++valid;
    const auto& a = *frames.at(pose->ref_seq);
    const auto& b = *frames.at(pose->cur_seq);
    const Eigen::Isometry3d& Tcd = a.T_color_depth;
    const Eigen::Isometry3d truth =
        Tcd * a.T_world_camera_gt->inverse() * *b.T_world_camera_gt * Tcd.inverse();
    std::printf(
        "pose %llu->%llu: rotation error %.4f deg, direction error %.3f deg, %d inliers, residual %.3f px\n",
        (unsigned long long)pose->ref_seq, (unsigned long long)pose->cur_seq,
        colour::testing::rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()),
        colour::testing::direction_error_deg(pose->T_ref_cur.translation(), truth.translation()),
        pose->inliers, pose->residual);
    EXPECT_LT(colour::testing::rotation_error_deg(pose->T_ref_cur.rotation(), truth.rotation()), 0.1);
    EXPECT_LT(colour::testing::direction_error_deg(pose->T_ref_cur.translation(), truth.translation()), 1.0);
  }
  EXPECT_EQ(valid, 5);  // keyframe pairs (0, 4), (4, 8) ... (16, 20)
  ASSERT_EQ(ties.size(), 5u);
  for (const auto& t : ties) {
    std::printf("pair %llu->%llu: %zu tie points with depth, %zu SFM-only\n", (unsigned long long)t->ref_seq,
                (unsigned long long)t->cur_seq, t->sfm.size(), t->sfm_only.size());
    EXPECT_GT(t->sfm.size(), 50u);  // ~11 cm per frame: the table (< 3 m) stays in view
    EXPECT_EQ(t->sfm.size(), t->depth.size());
    EXPECT_EQ(t->sfm_frame, "sfm/0");
  }
  EXPECT_TRUE(std::filesystem::exists(out_dir / "sfm_points.ply"));
}

}  // namespace
}  // namespace rgbdflow
