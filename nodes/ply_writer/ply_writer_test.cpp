// ply_writer through its real plugin (rgbdflow::Harness).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "rgbdflow/graph/harness.hpp"
#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/payloads.hpp"

namespace {

using rgbdflow::Harness;
using rgbdflow::test::TempDir;

TEST(PlyWriterNode, AccumulatesCloudsAndWritesMesh) {
  TempDir tmp;
  Harness h("ply_writer", {{"file", std::string("all.ply")}, {"accumulate", true}}, tmp.path());
  for (int k = 0; k < 3; ++k) {
    rgbdflow::PointCloud c;
    for (int i = 0; i < 10; ++i) c.points.emplace_back(k, i, 0);
    if (k == 1) c.colors.assign(10, {255, 0, 0});
    rgbdflow::Header hd;
    hd.seq = static_cast<std::uint64_t>(k);
    h.push("cloud", c, hd);
  }
  h.run();
  const auto r = rgbdflow::io::read_ply(tmp.file("all.ply"));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.cloud.points.size(), 30u);
  ASSERT_EQ(r.cloud.colors.size(), 30u);
  EXPECT_EQ(r.cloud.colors[0][0], 128);  // filled
  EXPECT_EQ(r.cloud.colors[10][0], 255);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("mesh.ply")));

  Harness m("ply_writer", {{"file", std::string("last.ply")}}, tmp.path());
  rgbdflow::TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  m.push("mesh", mesh);
  m.run();
  const auto rm = rgbdflow::io::read_ply(tmp.file("mesh.ply"));
  ASSERT_TRUE(rm.ok) << rm.error;
  EXPECT_EQ(rm.mesh.triangles.size(), 1u);
}

}  // namespace
