// `rgbdflow calibrate` algorithm on synthetic checkerboard renders with known
// intrinsics and poses (homography warp of a checkerboard texture, 4x supersampled
// and area-averaged): focal lengths within 0.5 %, extrinsics of the stereo pair,
// and the YAML the sources read.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io_test_util.hpp"
#include "rgbdflow/calib/calibrate.hpp"
#include "rgbdflow/io/camera_yaml.hpp"

namespace {

using rgbdflow::PinholeCamera;
namespace calib = rgbdflow::calib;

Eigen::Isometry3d board_pose(int k) {
  // Board 0.2 x 0.125 m (9x6 inner corners, 25 mm) 0.45-0.7 m away, tilted up to ~35°.
  const double rx = 0.55 * std::sin(1.3 * k), ry = 0.55 * std::cos(0.9 * k + 0.4),
               rz = 0.25 * std::sin(0.7 * k);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  // Centre the board (its centre is at (4, 2.5) squares from the origin corner) on the optical axis, shifted
  // a bit.
  const Eigen::Vector3d centre_board(0.1, 0.0625, 0);
  const Eigen::Vector3d centre_cam(0.06 * std::sin(2.1 * k), 0.04 * std::cos(1.7 * k),
                                   0.45 + 0.025 * (k % 10));
  T.translation() = centre_cam - T.linear() * centre_board;
  return T;
}

// Colour 640x480 and infrared 640x480 with different intrinsics; IR 16-bit.
struct Rig {
  PinholeCamera color{640, 480, 525.0, 527.5, 319.5, 241.0};
  PinholeCamera ir{640, 480, 572.0, 570.0, 322.0, 236.5};
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  Rig() {
    T_color_depth.linear() =
        Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.2, 1, 0).normalized()).toRotationMatrix();
    T_color_depth.translation() = Eigen::Vector3d(0.025, 0.002, -0.001);
  }
};

TEST(Calibrate, SyntheticRigFocalWithinHalfPercentAndExtrinsics) {
  const Rig rig;
  const calib::CalibOptions opt;  // 9x6, 25 mm
  std::vector<cv::Mat> color, ir;
  std::vector<std::string> names;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.f, 1.5f);
  for (int k = 0; k < 14; ++k) {
    const Eigen::Isometry3d T_c_b = board_pose(k);
    cv::Mat c = calib::render_checkerboard(rig.color, T_c_b, opt.board);
    cv::Mat i8 = calib::render_checkerboard(rig.ir, rig.T_color_depth.inverse() * T_c_b, opt.board);
    cv::Mat n(c.size(), CV_32F);
    for (auto it = n.begin<float>(); it != n.end<float>(); ++it) *it = noise(rng);
    cv::Mat cf;
    c.convertTo(cf, CV_32F);
    cf += n;
    cf.convertTo(c, CV_8U);
    cv::Mat c3;
    cv::cvtColor(c, c3, cv::COLOR_GRAY2BGR);
    cv::Mat i16;
    i8.convertTo(i16, CV_16U, 40.0);  // dim 16-bit infrared
    color.push_back(c3);
    ir.push_back(i16);
    names.push_back("view" + std::to_string(k));
  }
  // An image without a board is reported, not fatal.
  color.push_back(cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 120, 120)));
  names.push_back("empty");

  const auto rc = calib::calibrate_camera(color, names, opt);
  ASSERT_TRUE(rc.ok) << rc.error;
  EXPECT_EQ(rc.per_view_rms_px.size(), 14u);
  EXPECT_FALSE(rc.detections.back().found);
  EXPECT_LT(rc.rms_px, 0.3);
  EXPECT_NEAR(rc.camera.fx / rig.color.fx, 1.0, 0.005);
  EXPECT_NEAR(rc.camera.fy / rig.color.fy, 1.0, 0.005);
  EXPECT_NEAR(rc.camera.cx, rig.color.cx, 2.0);
  EXPECT_NEAR(rc.camera.cy, rig.color.cy, 2.0);

  // The infrared views go through a folder, as `rgbdflow calibrate --ir DIR` reads them
  // ($RGBDFLOW_CALIB_DUMP keeps the folders, e.g. to try the command by hand).
  rgbdflow::test::TempDir views;
  const char* dump = std::getenv("RGBDFLOW_CALIB_DUMP");
  const std::string root = dump ? std::string(dump) : views.path();
  std::filesystem::create_directories(root + "/ir");
  std::filesystem::create_directories(root + "/color");
  for (std::size_t k = 0; k < ir.size(); ++k) {
    cv::imwrite(root + "/ir/" + names[k] + ".png", ir[k]);
    cv::imwrite(root + "/color/" + names[k] + ".png", color[k]);
  }
  const calib::ImageFolder folder = calib::load_image_folder(root + "/ir");
  ASSERT_TRUE(folder.ok) << folder.error;
  ASSERT_EQ(folder.images.size(), 14u);
  EXPECT_EQ(folder.images[0].type(), CV_16UC1);
  const auto ri = calib::calibrate_camera(folder.images, folder.names, opt);
  ASSERT_TRUE(ri.ok) << ri.error;
  EXPECT_NEAR(ri.camera.fx / rig.ir.fx, 1.0, 0.005);
  EXPECT_NEAR(ri.camera.fy / rig.ir.fy, 1.0, 0.005);

  const auto st = calib::calibrate_stereo(rc, ri, opt);
  ASSERT_TRUE(st.ok) << st.error;
  EXPECT_EQ(st.pairs, 14);
  EXPECT_LT((st.T_color_depth.translation() - rig.T_color_depth.translation()).norm(), 0.002);
  EXPECT_LT(Eigen::AngleAxisd(st.T_color_depth.rotation().transpose() * rig.T_color_depth.rotation()).angle(),
            0.2 * M_PI / 180);
  std::printf(
      "colour fx %.3f (true %.1f, %.3f %%), fy %.3f; IR fx %.3f (true %.1f); rms %.3f px; baseline err %.2f "
      "mm\n",
      rc.camera.fx, rig.color.fx, 100 * (rc.camera.fx / rig.color.fx - 1), rc.camera.fy, ri.camera.fx,
      rig.ir.fx, rc.rms_px, 1000 * (st.T_color_depth.translation() - rig.T_color_depth.translation()).norm());

  // The YAML written for the sources reads back to the same cameras.
  rgbdflow::test::TempDir tmp;
  rgbdflow::io::CameraCalibration cal;
  cal.color = rc.camera;
  cal.depth = ri.camera;
  cal.color_distortion = rc.distortion;
  cal.depth_distortion = ri.distortion;
  cal.T_color_depth = st.T_color_depth;
  ASSERT_TRUE(rgbdflow::io::write_camera_yaml(tmp.file("camera.yaml"), cal).ok);
  const auto back = rgbdflow::io::read_camera_yaml(tmp.file("camera.yaml"));
  ASSERT_TRUE(back.ok) << back.error;
  EXPECT_NEAR(back.calibration.color.fx, rc.camera.fx, 1e-5);
  EXPECT_NEAR(back.calibration.depth.fy, ri.camera.fy, 1e-5);
}

TEST(Calibrate, TooFewViewsAndMixedSizesAreErrors) {
  const Rig rig;
  const calib::CalibOptions opt;
  std::vector<cv::Mat> imgs{calib::render_checkerboard(rig.color, board_pose(0), opt.board),
                            calib::render_checkerboard(rig.color, board_pose(1), opt.board)};
  auto r = calib::calibrate_camera(imgs, {"a", "b"}, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("found in 2 of 2"), std::string::npos) << r.error;
  imgs.push_back(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
  r = calib::calibrate_camera(imgs, {"a", "b", "small"}, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("small: image is 320x240"), std::string::npos) << r.error;
}

}  // namespace
