// Frame-to-model tracking is deterministic: the same kitchen-50 frames give bit-identical
// poses with one and with two TBB threads (fusion and ray-cast run on TBB inside).
// Skips when ../shared/data/kitchen-50 is absent.
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "rgbdflow/depth_tracking/depth_tracker.hpp"
#include "rgbdflow/io/tum_dataset.hpp"

namespace rgbdflow::mapping {
namespace {

std::string kitchen50() {
  const char* d = std::getenv("RGBDFLOW_TEST_DATA");
  return std::string(d ? d : "/work/shared/data") + "/kitchen-50";
}

TEST(TrackerDeterminism, Kitchen50SamePosesOnOneAndTwoThreads) {
  if (!std::filesystem::exists(kitchen50() + "/rgb.txt")) GTEST_SKIP() << "kitchen-50 not found";
  io::TumReader reader;
  io::TumOptions to;
  to.depth_max_m = 3.0;
  ASSERT_TRUE(reader.open(kitchen50(), to).ok);
  const std::size_t n = std::min<std::size_t>(reader.size(), 20);
  std::vector<cv::Mat> depth;
  PinholeCamera k;
  for (std::size_t i = 0; i < n; ++i) {
    io::TumFrameResult f = reader.load(i);
    ASSERT_TRUE(f.ok) << f.error;
    depth.push_back(f.frame.depth);
    k = f.frame.depth_camera;
  }
  auto run = [&](int threads) {
    std::vector<Eigen::Isometry3d> poses;
    tbb::task_arena arena(threads);
    arena.execute([&] {
      TrackerOptions o;
      o.reference = TrackReference::kModel;
      DepthTracker tracker(o);
      for (const auto& d : depth) poses.push_back(tracker.track(d, k).T_world_camera);
    });
    return poses;
  };
  const auto a = run(1), b = run(2), c = run(2);
  ASSERT_EQ(a.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(std::memcmp(a[i].data(), b[i].data(), sizeof(double) * 16), 0)
        << "frame " << i << " 1 vs 2 threads";
    EXPECT_EQ(std::memcmp(b[i].data(), c[i].data(), sizeof(double) * 16), 0)
        << "frame " << i << " run to run";
  }
  // And it tracked: the last pose moved away from the first.
  EXPECT_GT(a.back().translation().norm(), 0.01);
}

}  // namespace
}  // namespace rgbdflow::mapping
