// rgbdflow_io: PLY and TUM trajectory round trips, clouds appended into one, intrinsics
// YAML, association and interpolation, PNG files named by a pattern, and the errors of
// malformed files.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "io_test_util.hpp"
#include "rgbdflow/io/camera_yaml.hpp"
#include "rgbdflow/io/image_file.hpp"
#include "rgbdflow/io/ply.hpp"
#include "rgbdflow/io/trajectory.hpp"

namespace {

using rgbdflow::test::TempDir;
using rgbdflow::test::write_text;

TEST(Ply, CloudRoundTripBinaryWithNormalsAndColours) {
  TempDir tmp;
  rgbdflow::PointCloud c;
  for (int i = 0; i < 100; ++i) {
    c.points.emplace_back(0.1f * i, -0.5f * i, 1e-3f * i * i);
    c.normals.emplace_back(0, 0, i % 2 ? 1.f : -1.f);
    c.colors.push_back({static_cast<std::uint8_t>(i), 7, static_cast<std::uint8_t>(255 - i)});
  }
  const std::string path = tmp.file("sub/cloud.ply");
  ASSERT_TRUE(rgbdflow::io::write_ply(path, c).ok);
  std::ifstream in(path, std::ios::binary);
  std::string head(40, '\0');
  in.read(head.data(), 40);
  EXPECT_NE(head.find("format binary_little_endian 1.0"), std::string::npos);
  // Header + 100 × (12 + 12 + 3) bytes of vertex data.
  const auto r = rgbdflow::io::read_ply(path);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.has_faces);
  ASSERT_EQ(r.cloud.points.size(), 100u);
  ASSERT_EQ(r.cloud.normals.size(), 100u);
  ASSERT_EQ(r.cloud.colors.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(r.cloud.points[i], c.points[i]);  // float bits survive exactly
    EXPECT_EQ(r.cloud.normals[i], c.normals[i]);
    EXPECT_EQ(r.cloud.colors[i], c.colors[i]);
  }
}

TEST(Ply, MeshRoundTrip) {
  TempDir tmp;
  rgbdflow::TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  m.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {9, 9, 9}};
  ASSERT_TRUE(rgbdflow::io::write_ply(tmp.file("m.ply"), m).ok);
  const auto r = rgbdflow::io::read_ply(tmp.file("m.ply"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.has_faces);
  EXPECT_EQ(r.mesh.vertices, m.vertices);
  EXPECT_EQ(r.mesh.triangles, m.triangles);
  EXPECT_EQ(r.mesh.colors, m.colors);
  // Bad index: refused with the file named.
  m.triangles.push_back({0, 1, 4});
  const auto w = rgbdflow::io::write_ply(tmp.file("bad.ply"), m);
  EXPECT_FALSE(w.ok);
  EXPECT_NE(w.error.find("bad.ply"), std::string::npos);
}

// Meshes are written with vertex normals: unit length, the area-weighted mean of the
// adjacent faces, oriented by the winding (counter-clockwise seen from the front).
TEST(Ply, MeshHasVertexNormalsFromItsFaces) {
  TempDir tmp;
  rgbdflow::TriangleMesh m;
  // A unit square in z = 0 (two triangles, counter-clockwise seen from +z) and one
  // triangle in the plane x = 2, counter-clockwise seen from +x.
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 0, 1}, {2, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 6, 5}};
  ASSERT_TRUE(rgbdflow::io::write_ply(tmp.file("n.ply"), m).ok);
  const auto r = rgbdflow::io::read_ply(tmp.file("n.ply"));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.cloud.normals.size(), m.vertices.size());
  for (int i = 0; i < 4; ++i)
    EXPECT_LT((r.cloud.normals[i] - Eigen::Vector3f(0, 0, 1)).norm(), 1e-6f) << "vertex " << i;
  for (int i = 4; i < 7; ++i)
    EXPECT_LT((r.cloud.normals[i] - Eigen::Vector3f(1, 0, 0)).norm(), 1e-6f) << "vertex " << i;
  // A vertex shared by two faces of unequal area: the mean is weighted by area,
  // (0, 0, 4) + (0, 2, 0) -> (0, 1, 2) / sqrt(5), not (0, 1, 1) / sqrt(2).
  rgbdflow::TriangleMesh w;
  w.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}};
  w.triangles = {{0, 1, 2}, {0, 3, 1}};  // area 2 facing +z, area 1 facing +y
  ASSERT_TRUE(rgbdflow::io::write_ply(tmp.file("w.ply"), w).ok);
  const auto rw = rgbdflow::io::read_ply(tmp.file("w.ply"));
  ASSERT_TRUE(rw.ok) << rw.error;
  EXPECT_LT((rw.cloud.normals[0] - Eigen::Vector3f(0, 1, 2).normalized()).norm(), 1e-6f);
  EXPECT_NEAR(rw.cloud.normals[0].norm(), 1.0f, 1e-6f);
  EXPECT_EQ(rw.mesh.triangles, w.triangles);
}

TEST(Ply, ReadsAsciiQuadsAndRejectsGarbage) {
  TempDir tmp;
  write_text(
      tmp.file("a.ply"),
      "ply\nformat ascii 1.0\ncomment quad\nelement vertex 4\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar intensity\nelement face 1\nproperty list uchar uint vertex_index\n"
      "end_header\n0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3\n");
  const auto r = rgbdflow::io::read_ply(tmp.file("a.ply"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.mesh.triangles.size(), 2u);  // fan
  EXPECT_EQ(r.mesh.vertices[2], Eigen::Vector3f(1, 1, 0));

  write_text(tmp.file("g.ply"), "not a ply\n");
  auto g = rgbdflow::io::read_ply(tmp.file("g.ply"));
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.error.find("g.ply:1"), std::string::npos) << g.error;
  write_text(tmp.file("t.ply"),
             "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
             "property float y\nproperty float z\nend_header\nabc");
  g = rgbdflow::io::read_ply(tmp.file("t.ply"));
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.error.find("truncated"), std::string::npos) << g.error;
  g = rgbdflow::io::read_ply(tmp.file("missing.ply"));
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.error.find("missing.ply"), std::string::npos);
}

TEST(Ply, ValuesOutsideTheirTypeAreErrorsNotUndefinedConversions) {
  // Found by fuzz_ply_reader (tests/fuzz/corpus/ply/regress-colour-552.ply): an ASCII
  // uchar of 552 was converted to uint8 (undefined behaviour).
  TempDir tmp;
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n";
  write_text(tmp.file("c.ply"), head +
                                    "property float z\nproperty uchar red\nproperty uchar green\n"
                                    "property uchar blue\nend_header\n0 0 0 552 0 0\n");
  auto r = rgbdflow::io::read_ply(tmp.file("c.ply"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("out of the range"), std::string::npos) << r.error;
  write_text(tmp.file("f.ply"), head + "property double z\nend_header\n0 0 1e300\n");
  r = rgbdflow::io::read_ply(tmp.file("f.ply"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("float range"), std::string::npos) << r.error;
  write_text(tmp.file("i.ply"),
             head +
                 "property float z\nelement face 1\nproperty list uchar uint vertex_indices\n"
                 "end_header\n0 0 0\n3 0 0 4000000000\n");
  r = rgbdflow::io::read_ply(tmp.file("i.ply"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("face index out of range"), std::string::npos) << r.error;
}

TEST(Ply, ASecondVertexElementIsRefused) {
  // Found by fuzz_ply_reader in CI (tests/fuzz/corpus/ply/two-vertex-elements.ply): a
  // second vertex element without normals gave a cloud with fewer normals than points.
  TempDir tmp;
  write_text(tmp.file("v.ply"),
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
             "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
             "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
             "end_header\n0 0 0 0 0 1\n1 1 1\n");
  const auto r = rgbdflow::io::read_ply(tmp.file("v.ply"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("v.ply:10"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("second 'vertex' element"), std::string::npos) << r.error;
}

TEST(Trajectory, RoundTripKeepsPosesToNanometres) {
  TempDir tmp;
  std::vector<rgbdflow::io::TimedPose> poses;
  for (int i = 0; i < 20; ++i) {
    rgbdflow::io::TimedPose p;
    p.stamp_s = 1305031102.175304 + 0.033 * i;
    p.T_world_camera.linear() =
        Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(0.123456789 * i, -2.5, 1e-3 * i);
    poses.push_back(p);
  }
  ASSERT_TRUE(rgbdflow::io::write_tum_trajectory(tmp.file("t.txt"), poses, "test trajectory").ok);
  const auto r = rgbdflow::io::read_tum_trajectory(tmp.file("t.txt"));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.poses.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(r.poses[i].stamp_s, poses[i].stamp_s, 1e-6);
    EXPECT_LT((r.poses[i].T_world_camera.translation() - poses[i].T_world_camera.translation()).norm(), 1e-9);
    EXPECT_LT((r.poses[i].T_world_camera.linear() - poses[i].T_world_camera.linear()).norm(), 1e-8);
  }
  EXPECT_EQ(r.lines.front(), 3);  // two comment lines first
}

TEST(Trajectory, MalformedLinesNameFileAndLine) {
  TempDir tmp;
  write_text(tmp.file("bad.txt"), "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  auto r = rgbdflow::io::read_tum_trajectory(tmp.file("bad.txt"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("bad.txt:3:"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("expected 8 numbers"), std::string::npos) << r.error;

  write_text(tmp.file("nan.txt"), "1.0 0 0 0 0 0 0 1\n2.0 0 x 0 0 0 0 1\n3.0 0 0 0 0 0 0 1\n");
  r = rgbdflow::io::read_tum_trajectory(tmp.file("nan.txt"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("nan.txt:2:"), std::string::npos) << r.error;
  r = rgbdflow::io::read_tum_trajectory(tmp.file("nan.txt"), {false, true});  // skip malformed
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.poses.size(), 2u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("nan.txt:2:"), std::string::npos);

  write_text(tmp.file("unsorted.txt"), "1.0 0 0 0 0 0 0 1\n3.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0 1\n");
  r = rgbdflow::io::read_tum_trajectory(tmp.file("unsorted.txt"), {true, true});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("unsorted.txt:3:"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("not strictly increasing"), std::string::npos) << r.error;
  // Commas and tabs separate fields like in the TUM scripts.
  write_text(tmp.file("comma.txt"), "1.0,1,2,3,0,0,0,1\n2.0\t1\t2\t3\t0\t0\t0\t1\n");
  r = rgbdflow::io::read_tum_trajectory(tmp.file("comma.txt"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.poses[1].T_world_camera.translation(), Eigen::Vector3d(1, 2, 3));
}

TEST(Trajectory, AssociateGreedyByDifference) {
  // 1.00 is the nearest for both 1.004 and 1.008: the smaller difference wins and
  // 1.008 falls back to 1.02 (12 ms < 20 ms). 5.0 has no partner.
  const std::vector<double> a{1.0, 1.02, 5.0}, b{1.004, 1.008};
  const auto m = rgbdflow::io::associate(a, b, 0.0, 0.02);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], (std::pair<std::size_t, std::size_t>{0, 0}));
  EXPECT_EQ(m[1], (std::pair<std::size_t, std::size_t>{1, 1}));
  // Strict '<': exactly max_difference apart does not match (binary-exact values).
  EXPECT_TRUE(rgbdflow::io::associate({1.0}, {1.25}, 0.0, 0.25).empty());
  EXPECT_EQ(rgbdflow::io::associate({1.0}, {1.25}, -0.25, 0.02).size(), 1u);
}

TEST(Trajectory, InterpolateSlerp) {
  std::vector<rgbdflow::io::TimedPose> gt(2);
  gt[0].stamp_s = 1.0;
  gt[1].stamp_s = 2.0;
  gt[1].T_world_camera.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  gt[1].T_world_camera.translation() = Eigen::Vector3d(2, 0, 0);
  const auto T = rgbdflow::io::interpolate_pose(gt, 1.25, 0.02);
  ASSERT_TRUE(T);
  EXPECT_NEAR(T->translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(T->rotation()).angle(), 0.25, 1e-12);
  EXPECT_TRUE(rgbdflow::io::interpolate_pose(gt, 2.01, 0.02));
  EXPECT_FALSE(rgbdflow::io::interpolate_pose(gt, 2.05, 0.02));
  EXPECT_FALSE(rgbdflow::io::interpolate_pose(gt, 0.5, 0.02));
  EXPECT_FALSE(rgbdflow::io::interpolate_pose(gt, 1.5, 0.02, 0.5));  // gap 1 s > 0.5 s
}

TEST(CameraYaml, ReadsKitchenFormatAndRoundTripsSections) {
  TempDir tmp;
  write_text(tmp.file("flat.yaml"),
             "# comment\nwidth: 640\nheight: 480\nfx: 585.0\nfy: 585.0\ncx: 320.0\ncy: 240.0\n"
             "depth_scale: 1000.0   # raw / scale = m\n");
  auto r = rgbdflow::io::read_camera_yaml(tmp.file("flat.yaml"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.calibration.color.width, 640);
  EXPECT_DOUBLE_EQ(r.calibration.depth.fx, 585.0);
  EXPECT_DOUBLE_EQ(*r.calibration.depth_scale, 1000.0);
  EXPECT_FALSE(r.calibration.T_color_depth);

  rgbdflow::io::CameraCalibration c;
  c.color = {1280, 720, 900.5, 901.25, 640.1, 360.2};
  c.depth = {640, 480, 580.0, 581.0, 319.5, 239.5};
  c.color_distortion = {0.1, -0.2, 0.001, 0.002, 0.05};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.025, 0.001, 0.0);
  c.T_color_depth = T;
  c.color_rms_px = 0.12;
  ASSERT_TRUE(rgbdflow::io::write_camera_yaml(tmp.file("cal.yaml"), c, "test").ok);
  r = rgbdflow::io::read_camera_yaml(tmp.file("cal.yaml"));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.calibration.color.width, 1280);
  EXPECT_NEAR(r.calibration.color.fy, 901.25, 1e-6);
  EXPECT_EQ(r.calibration.depth.height, 480);
  EXPECT_NEAR(r.calibration.depth.cx, 319.5, 1e-6);
  EXPECT_EQ(r.calibration.color_distortion.size(), 5u);
  ASSERT_TRUE(r.calibration.T_color_depth);
  EXPECT_LT((r.calibration.T_color_depth->matrix() - T.matrix()).norm(), 1e-8);

  write_text(tmp.file("bad.yaml"), "width: 640\nheight: 480\nfx: abc\nfy: 1\ncx: 1\ncy: 1\n");
  r = rgbdflow::io::read_camera_yaml(tmp.file("bad.yaml"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("bad.yaml:3:"), std::string::npos) << r.error;
  write_text(tmp.file("part.yaml"), "width: 640\nheight: 480\nfx: 500\n");
  r = rgbdflow::io::read_camera_yaml(tmp.file("part.yaml"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("incomplete"), std::string::npos) << r.error;
  write_text(tmp.file("syntax.yaml"), "width: 640\n  height: [480\n");
  r = rgbdflow::io::read_camera_yaml(tmp.file("syntax.yaml"));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("syntax.yaml:"), std::string::npos) << r.error;
}

TEST(CameraYaml, TumPresets) {
  EXPECT_DOUBLE_EQ(rgbdflow::io::tum_preset("fr1")->fx, 517.3);
  EXPECT_DOUBLE_EQ(rgbdflow::io::tum_preset("fr3")->cy, 247.6);
  EXPECT_FALSE(rgbdflow::io::tum_preset("fr4"));
}

TEST(Ply, AppendedCloudsFillTheAttributesOnlyOneSideHas) {
  rgbdflow::PointCloud a, b, c;
  a.points.assign(2, Eigen::Vector3f(1, 0, 0));
  b.points.assign(3, Eigen::Vector3f(2, 0, 0));
  b.colors.assign(3, {255, 0, 0});
  c.points.assign(1, Eigen::Vector3f(3, 0, 0));
  c.normals.assign(1, Eigen::Vector3f(0, 0, 1));
  rgbdflow::io::append_cloud(a, b);
  ASSERT_EQ(a.points.size(), 5u);
  ASSERT_EQ(a.colors.size(), 5u);
  EXPECT_TRUE(a.normals.empty()) << "no side had normals";
  EXPECT_EQ(a.colors[0][0], 128);  // filled grey
  EXPECT_EQ(a.colors[2][0], 255);
  rgbdflow::io::append_cloud(a, c);
  ASSERT_EQ(a.points.size(), 6u);
  ASSERT_EQ(a.normals.size(), 6u);
  ASSERT_EQ(a.colors.size(), 6u);
  EXPECT_EQ(a.normals[0], Eigen::Vector3f::Zero());
  EXPECT_EQ(a.normals[5], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(a.colors[5][0], 128);
}

TEST(ImageFile, PatternNeedsExactlyOneIntegerConversion) {
  using rgbdflow::io::check_seq_pattern;
  EXPECT_EQ(check_seq_pattern("img_%06d.png"), "");
  EXPECT_EQ(check_seq_pattern("{name}/%-4d_100%%.png"), "");
  EXPECT_NE(check_seq_pattern("img.png"), "");
  EXPECT_NE(check_seq_pattern("%d_%d.png"), "");
  EXPECT_NE(check_seq_pattern("%s_%d.png").find("exactly one %d"), std::string::npos);
  EXPECT_EQ(rgbdflow::io::format_seq_pattern("p/{name}_%04d.png", 42, "depth"), "p/depth_0042.png");
  EXPECT_EQ(rgbdflow::io::format_seq_pattern("{name}{name}%d", 7, ""), "imageimage7");
}

TEST(ImageFile, PngKeepsEightAndSixteenBitAndScalesDepth) {
  TempDir tmp;
  const cv::Mat c(4, 5, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(rgbdflow::io::write_png(tmp.file("a/c.png"), c, 1000));
  EXPECT_EQ(cv::imread(tmp.file("a/c.png"), cv::IMREAD_UNCHANGED).at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  ASSERT_TRUE(rgbdflow::io::write_png(tmp.file("d.png"), cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.5)), 1000));
  const cv::Mat d = cv::imread(tmp.file("d.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(d.at<std::uint16_t>(0, 0), 1500);
  const auto empty = rgbdflow::io::write_png(tmp.file("e.png"), cv::Mat(), 1000);
  EXPECT_FALSE(empty);
  EXPECT_NE(empty.error.find("e.png"), std::string::npos) << empty.error;
  const auto two = rgbdflow::io::write_png(tmp.file("f.png"), cv::Mat(2, 2, CV_64FC2), 1000);
  EXPECT_FALSE(two);
  EXPECT_NE(two.error.find("PNG needs"), std::string::npos) << two.error;
}

}  // namespace
