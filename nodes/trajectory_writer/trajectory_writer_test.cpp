// trajectory_writer through its real plugin (rgbdflow::Harness).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/io/trajectory.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::test::TempDir;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

TEST(TrajectoryWriterNode, WritesValidPosesInFlushAndCountsInvalid) {
  TempDir tmp;
  Harness h("trajectory_writer", {{"file", std::string("sub/traj.txt")}}, tmp.path());
  for (int i = 0; i < 6; ++i) {
    rgbdflow::PoseStamped p;
    p.stamp_s = 10 + 0.5 * i;
    p.T_world_camera.translation() = Eigen::Vector3d(i, 0, 0);
    p.valid = i != 3;
    rgbdflow::Header hd;
    hd.seq = static_cast<std::uint64_t>(i);
    h.push("pose", p, hd);
  }
  h.run(SIZE_MAX, false);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("sub/traj.txt")));  // nothing before flush
  h.run();                                                          // flushes
  const auto r = rgbdflow::io::read_tum_trajectory(tmp.file("sub/traj.txt"));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.poses.size(), 5u);
  EXPECT_DOUBLE_EQ(r.poses[3].stamp_s, 12.0);  // pose 3 (invalid) left out
  EXPECT_EQ(r.poses[3].T_world_camera.translation().x(), 4);
  ASSERT_EQ(h.warnings().size(), 1u);
  EXPECT_HAS(h.warnings()[0], "1 invalid pose");
}

}  // namespace
