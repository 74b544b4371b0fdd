// map.vdb as other OpenVDB tools read it (read here with OpenVDB itself, not through
// TsdfVolume): a level-set "tsdf" with the rgbdflow metadata, and colour as a Vec3f
// grid "Cd" with RGB in 0-1 (the OpenVDB / Houdini convention); reading it back
// restores the colours the volume fused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include "analytic_scene.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"

namespace rgbdflow::vdb {
namespace {

TEST(VdbFile, ColourIsACdGridInZeroToOneAndTheTsdfALevelSet) {
  TsdfOptions opt;
  opt.voxel_m = 0.02;
  opt.truncation_m = 0.06;
  TsdfVolume vol(opt);
  test::Scene scene;
  scene.boxes.push_back({Eigen::Vector3d(-0.2, -0.2, -0.2), Eigen::Vector3d(0.2, 0.2, 0.2)});
  const PinholeCamera K = test::test_camera();
  DepthObservation obs;
  obs.T_world_camera = test::look_at(Eigen::Vector3d(1, 0.5, 0.4), Eigen::Vector3d::Zero());
  obs.depth = scene.render(K, obs.T_world_camera);
  obs.depth_camera = K;
  obs.color = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
  obs.color_camera = K;
  ASSERT_TRUE(vol.integrate(obs).integrated);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("rgbdflow_vdb_file_" + std::to_string(::getpid()) + ".vdb"))
          .string();
  ASSERT_TRUE(vol.save(path).ok);

  openvdb::initialize();
  openvdb::io::File file(path);
  file.open();
  EXPECT_FALSE(file.hasGrid("color"));
  ASSERT_TRUE(file.hasGrid("Cd"));
  auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
  ASSERT_TRUE(cd) << "Cd is not a Vec3f grid";
  EXPECT_EQ(cd->getVectorType(), openvdb::VEC_INVARIANT);
  std::size_t n = 0;
  for (auto it = cd->cbeginValueOn(); it; ++it, ++n) {
    const openvdb::Vec3s c = *it;  // RGB of a uniform (30, 20, 10) image
    ASSERT_NEAR(c[0], 30.0f / 255.0f, 1e-5f);
    ASSERT_NEAR(c[1], 20.0f / 255.0f, 1e-5f);
    ASSERT_NEAR(c[2], 10.0f / 255.0f, 1e-5f);
  }
  EXPECT_GT(n, 100u);
  auto tsdf = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("tsdf"));
  ASSERT_TRUE(tsdf);
  EXPECT_EQ(tsdf->getGridClass(), openvdb::GRID_LEVEL_SET);
  EXPECT_DOUBLE_EQ(tsdf->metaValue<double>("rgbdflow_voxel_m"), 0.02);
  EXPECT_EQ(cd->metaValue<std::string>("rgbdflow_mode"), "weighted");
  file.close();

  // Back through TsdfVolume: the colours are 0-255 again (the mesh's vertex colours).
  IoResult r;
  auto back = TsdfVolume::load(path, &r);
  ASSERT_TRUE(back) << r.error;
  const Mesh a = vol.extract_mesh(), b = back->extract_mesh();
  ASSERT_FALSE(b.colors.empty());
  ASSERT_EQ(a.colors.size(), b.colors.size());
  for (std::size_t i = 0; i < a.colors.size(); ++i)  // 0-255 -> 0-1 -> 0-255: float rounding only
    for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(a.colors[i][k] - b.colors[i][k]), 1) << i;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rgbdflow::vdb
