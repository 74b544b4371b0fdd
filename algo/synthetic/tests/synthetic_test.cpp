// Algorithm tests of the synthetic RGB-D renderer: exact geometry, sensor model
// statistics, reproducibility, texture richness (SIFT) and the boxes sequence.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/synthetic/render.hpp"

namespace {

using namespace rgbdflow::synth;

SensorOptions exact_sensor(SceneKind kind = SceneKind::kRoom) {
  SensorOptions o = default_sensor(kind);
  o.noise_c0_m = 0;
  o.noise_c2 = 0;
  o.quantisation = Quantisation::kNone;
  o.grazing_deg = 90;
  return o;
}

/// One textured rectangle of 20 x 20 m through p0 with normal n (towards the camera).
Scene plane_scene(const Eigen::Vector3d& p0, const Eigen::Vector3d& n) {
  Scene s;
  s.materials.push_back(Material{});
  Face f;
  f.center = p0;
  f.normal = n.normalized();
  f.axis_u = f.normal.unitOrthogonal();
  f.axis_v = f.normal.cross(f.axis_u);
  f.half_u = f.half_v = 10.0;
  s.faces.push_back(f);
  return s;
}

int sift_count(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> kp;
  cv::SIFT::create()->detect(gray, kp);
  return static_cast<int>(kp.size());
}

TEST(SyntheticScene, DistanceToSurfaceIsExact) {
  const Scene s = plane_scene({0, 0, 2}, {0, 0, -1});
  EXPECT_NEAR(distance_to_surface(s, {0.3, -0.2, 1.25}), 0.75, 1e-12);
  EXPECT_NEAR(distance_to_surface(s, {13.0, 0.0, 2.0}), 3.0, 1e-12);  // beyond the rectangle's edge
  const Sequence room({});
  for (const auto& p : sample_surface(room.static_scene(), 0.1))
    ASSERT_LT(distance_to_surface(room.static_scene(), p), 1e-12);
  EXPECT_GT(sample_surface(room.static_scene(), 0.1).size(), 10000u);
}

TEST(SyntheticRender, FrontalPlaneDepthIsExact) {
  const Scene s = plane_scene({0, 0, 2}, {0, 0, -1});
  Renderer r(exact_sensor());
  const RenderedFrame f = r.render(s, Eigen::Isometry3d::Identity(), 0);
  ASSERT_EQ(f.depth.type(), CV_32F);
  double max_err = 0;
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u)
      max_err = std::max(max_err, std::abs(f.depth.at<float>(v, u) - 2.0));
  EXPECT_LT(max_err, 1e-6);
}

TEST(SyntheticRender, TiltedPlaneAtKnownPoseIsExact) {
  // Plane n.X = n.p0 in the world; camera at a known pose; depth = (n.(p0 - c)) / (n.R ray).
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, -1.0).normalized();
  const Eigen::Vector3d p0(0.5, 0.2, 2.5);
  const Scene s = plane_scene(p0, n);
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T_world_camera.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  SensorOptions o = exact_sensor();
  o.depth_max_m = 100;
  Renderer r(o);
  const RenderedFrame f = r.render(s, T_world_camera, 0);
  const rgbdflow::PinholeCamera& c = o.depth_camera;
  double max_err = 0;
  int valid = 0;
  for (int v = 0; v < c.height; v += 3)
    for (int u = 0; u < c.width; u += 3) {
      const Eigen::Vector3d ray((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      const Eigen::Vector3d n_c = T_world_camera.linear().transpose() * n;
      const double z = n.dot(p0 - T_world_camera.translation()) / n_c.dot(ray);
      const float got = f.depth.at<float>(v, u);
      if (got > 0) ++valid;
      max_err = std::max(max_err, std::abs(got - z));
    }
  EXPECT_EQ(valid, ((c.height + 2) / 3) * ((c.width + 2) / 3));
  EXPECT_LT(max_err, 1e-6);
}

void expect_points_on_surface(SceneKind kind, int frame) {
  SequenceOptions so;
  so.kind = kind;
  const Sequence seq(so);
  SensorOptions o = exact_sensor(kind);
  o.depth_max_m = 100;
  Renderer r(o);
  const Scene scene = seq.scene_at(frame);
  const Eigen::Isometry3d T = seq.T_world_camera(frame);
  const RenderedFrame f = r.render(scene, T, static_cast<std::uint64_t>(frame));
  const rgbdflow::PinholeCamera& c = o.depth_camera;
  double worst = 0, worst_far = 0;  // within 3 m; beyond, relative to z (float depth)
  int valid = 0;
  for (int v = 1; v < c.height; v += 4)
    for (int u = 1; u < c.width; u += 3) {
      const double z = f.depth.at<float>(v, u);
      if (z <= 0) continue;
      ++valid;
      const Eigen::Vector3d p = T * Eigen::Vector3d((u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z);
      const double d = distance_to_surface(scene, p);
      if (z <= 3.0)
        worst = std::max(worst, d);
      else
        worst_far = std::max(worst_far, d / z);
    }
  EXPECT_EQ(valid, ((c.height + 2) / 4) * ((c.width + 1) / 3)) << "closed scenes: every pixel sees a surface";
  EXPECT_LT(worst, 1e-6) << scene_kind_name(kind) << " frame " << frame;
  EXPECT_LT(worst_far, 3e-7) << scene_kind_name(kind) << " frame " << frame;
}

TEST(SyntheticRender, BackProjectedDepthLiesOnTrueSurfaces) {
  expect_points_on_surface(SceneKind::kRoom, 0);
  expect_points_on_surface(SceneKind::kRoom, 170);
  expect_points_on_surface(SceneKind::kCorridor, 150);
  expect_points_on_surface(SceneKind::kBoxes, 35);
}

TEST(SyntheticRender, NoiseFollowsSigmaOfZ) {
  SensorOptions o = default_sensor(SceneKind::kRoom);
  o.quantisation = Quantisation::kNone;
  Renderer r(o);
  for (double z : {0.5, 1.2, 2.0, 2.9}) {
    const Scene s = plane_scene({0, 0, z}, {0, 0, -1});
    const RenderedFrame f = r.render(s, Eigen::Isometry3d::Identity(), 7);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int v = 0; v < f.depth.rows; ++v)
      for (int u = 0; u < f.depth.cols; ++u) {
        const double e = f.depth.at<float>(v, u) - z;
        sum += e;
        sum2 += e * e;
        ++n;
      }
    const double mean = sum / n;
    const double sd = std::sqrt(sum2 / n - mean * mean);
    const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    EXPECT_NEAR(sd / sigma, 1.0, 0.03) << "z = " << z;
    EXPECT_LT(std::abs(mean), 0.02 * sigma) << "z = " << z;
  }
}

TEST(SyntheticRender, NoisyFramesScaleSigma) {
  SensorOptions o = default_sensor(SceneKind::kRoom);
  o.quantisation = Quantisation::kNone;
  o.noisy_share = 0.5;
  o.noisy_scale = 3.0;
  Renderer r(o);
  const Scene s = plane_scene({0, 0, 2.0}, {0, 0, -1});
  int noisy = 0, clean = 0;
  for (int i = 0; i < 40 && (noisy == 0 || clean == 0); ++i) {
    const RenderedFrame f = r.render(s, Eigen::Isometry3d::Identity(), i);
    cv::Scalar mean, sd;
    cv::meanStdDev(f.depth - 2.0, mean, sd);
    const double sigma = f.effects.noise_scale * (0.0012 + 0.0019 * 1.6 * 1.6);
    EXPECT_NEAR(sd[0] / sigma, 1.0, 0.03) << "frame " << i;
    (f.effects.noise_scale > 1 ? noisy : clean) += 1;
  }
  EXPECT_GT(noisy, 0);
  EXPECT_GT(clean, 0);
}

TEST(SyntheticRender, ThreadsGiveIdenticalImages) {
  SequenceOptions so;
  so.kind = SceneKind::kCorridor;
  const Sequence seq(so);
  SensorOptions o = default_sensor(SceneKind::kCorridor);
  o.dropout_share = 0.02;
  Renderer one(o);
  o.threads = 2;
  Renderer two(o);
  const RenderedFrame a = one.render(seq.scene_at(42), seq.T_world_camera(42), 42);
  const RenderedFrame b = two.render(seq.scene_at(42), seq.T_world_camera(42), 42);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
}

TEST(SyntheticRender, ColourCameraFollowsTColorDepth) {
  // Depth points mapped with T_color_depth land where the colour camera sees the same
  // surface at the same distance (exact colour-camera depth of the renderer).
  SequenceOptions so;
  const Sequence seq(so);
  SensorOptions o = exact_sensor();
  o.color_camera = o.color_camera.scaled(960, 720);
  o.T_color_depth.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  o.T_color_depth.translation() = Eigen::Vector3d(-0.05, 0.01, 0.0);
  Renderer r(o);
  const int i = 60;
  const Scene scene = seq.scene_at(i);
  const Eigen::Isometry3d T = seq.T_world_camera(i);
  const RenderedFrame f = r.render(scene, T, i);
  // The colour camera alone, as the depth camera of a second renderer at T_world_color.
  SensorOptions oc = o;
  oc.depth_camera = o.color_camera;
  oc.T_color_depth = Eigen::Isometry3d::Identity();
  oc.depth_max_m = 100;
  Renderer rc(oc);
  const RenderedFrame fc = rc.render(scene, T * o.T_color_depth.inverse(), i);
  EXPECT_EQ(cv::norm(f.color, fc.color, cv::NORM_INF), 0.0);
  const cv::Mat& zc = fc.depth;
  const rgbdflow::PinholeCamera& d = o.depth_camera;
  const rgbdflow::PinholeCamera& c = o.color_camera;
  int checked = 0, agree = 0;
  for (int v = 5; v < d.height; v += 10)
    for (int u = 5; u < d.width; u += 10) {
      const double z = f.depth.at<float>(v, u);
      if (z <= 0) continue;
      const Eigen::Vector3d q =
          o.T_color_depth * Eigen::Vector3d((u - d.cx) * z / d.fx, (v - d.cy) * z / d.fy, z);
      const double uc = c.fx * q.x() / q.z() + c.cx, vc = c.fy * q.y() / q.z() + c.cy;
      const int iu = static_cast<int>(std::lround(uc)), iv = static_cast<int>(std::lround(vc));
      if (iu < 1 || iv < 1 || iu >= c.width - 1 || iv >= c.height - 1) continue;
      ++checked;
      // Sub-pixel offset: compare with the nearest colour pixel's depth, allowing the
      // depth slope over half a pixel; occlusion edges are the rare exceptions.
      if (std::abs(zc.at<float>(iv, iu) - q.z()) < 0.01 * q.z()) ++agree;
    }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(agree, 0.97 * checked);
}

TEST(SyntheticRender, QuantisationSteps) {
  SensorOptions o = default_sensor(SceneKind::kRoom);
  o.quant_step_m = 0.005;
  Renderer r(o);
  const Scene s = plane_scene({0, 0, 1.5}, Eigen::Vector3d(0.3, 0, -1));
  const RenderedFrame f = r.render(s, Eigen::Isometry3d::Identity(), 0);
  for (int v = 0; v < f.depth.rows; v += 7)
    for (int u = 0; u < f.depth.cols; u += 7) {
      const double z = f.depth.at<float>(v, u);
      ASSERT_NEAR(z / 0.005, std::round(z / 0.005), 1e-3);
    }
  // Disparity quantisation: z = f b / (k step).
  o.quantisation = Quantisation::kDisparity;
  o.noise_c0_m = o.noise_c2 = 0;
  Renderer rd(o);
  const RenderedFrame g = rd.render(s, Eigen::Isometry3d::Identity(), 0);
  const double fb = o.depth_camera.fx * o.stereo_baseline_m;
  const double k = fb / g.depth.at<float>(240, 320) / o.disparity_step_px;
  EXPECT_NEAR(k, std::round(k), 1e-3);
}

TEST(SyntheticRender, GrazingSurfacesLoseDepth) {
  // A plane seen at 85 deg incidence at the image centre.
  const double a = 85.0 * M_PI / 180.0;
  const Eigen::Vector3d n(std::sin(a), 0, -std::cos(a));
  const Scene s = plane_scene({0, 0, 1.0}, n);
  SensorOptions o = exact_sensor();
  const rgbdflow::PinholeCamera& c = o.depth_camera;
  const Eigen::Vector3d ray((320 - c.cx) / c.fx, (240 - c.cy) / c.fy, 1.0);
  const double z = n.dot(Eigen::Vector3d(0, 0, 1.0)) / n.dot(ray);
  o.grazing_deg = 80;
  Renderer r80(o);
  EXPECT_EQ(r80.render(s, Eigen::Isometry3d::Identity(), 0).depth.at<float>(240, 320), 0.0f);
  o.grazing_deg = 89;
  Renderer r89(o);
  EXPECT_NEAR(r89.render(s, Eigen::Isometry3d::Identity(), 0).depth.at<float>(240, 320), z, 1e-6);
}

TEST(SyntheticRender, RangeLimitCutsDepthButNotColour) {
  SequenceOptions so;
  so.kind = SceneKind::kCorridor;
  const Sequence seq(so);
  SensorOptions o = default_sensor(SceneKind::kCorridor);
  Renderer r(o);
  const int i = 100;
  const RenderedFrame f = r.render(seq.scene_at(i), seq.T_world_camera(i), i);
  double max_z = 0;
  cv::minMaxLoc(f.depth, nullptr, &max_z);
  EXPECT_LE(max_z, o.depth_max_m + 0.02);
  // Colour pixels whose true depth is beyond the limit are textured, not blank.
  const Eigen::Isometry3d T_world_color = seq.T_world_camera(i) * o.T_color_depth.inverse();
  const cv::Mat zc = r.exact_depth(seq.scene_at(i), o.color_camera, T_world_color);
  cv::Mat far = zc > o.depth_max_m;
  EXPECT_GT(cv::countNonZero(far), static_cast<int>(0.2 * far.total()));
  cv::Mat gray;
  cv::cvtColor(f.color, gray, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, sd;
  cv::meanStdDev(gray, mean, sd, far);
  EXPECT_GT(mean[0], 30.0);
  EXPECT_GT(sd[0], 10.0);
}

TEST(SyntheticRender, ReproducibleBySeedAndFrame) {
  SequenceOptions so;
  const Sequence seq(so);
  SensorOptions o = default_sensor(SceneKind::kRoom);
  o.blur_share = 0.5;
  o.exposure_share = 0.5;
  o.dropout_share = 0.01;
  Renderer a(o), b(o);
  const RenderedFrame a5 = a.render(seq.scene_at(5), seq.T_world_camera(5), 5);
  b.render(seq.scene_at(3), seq.T_world_camera(3), 3);  // order does not matter
  const RenderedFrame b5 = b.render(seq.scene_at(5), seq.T_world_camera(5), 5);
  EXPECT_EQ(cv::norm(a5.depth, b5.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a5.color, b5.color, cv::NORM_INF), 0.0);
  o.seed = 2;
  Renderer c(o);
  const RenderedFrame c5 = c.render(seq.scene_at(5), seq.T_world_camera(5), 5);
  EXPECT_GT(cv::norm(a5.depth, c5.depth, cv::NORM_INF), 0.0);
}

TEST(SyntheticRender, EffectSharesAndBlur) {
  SensorOptions o = default_sensor(SceneKind::kRoom);
  o.blur_share = 0.3;
  o.exposure_share = 0.2;
  int blurred = 0, exposed = 0;
  for (int i = 0; i < 2000; ++i) {
    const FrameEffects e = frame_effects(o, static_cast<std::uint64_t>(i));
    blurred += e.blurred;
    exposed += e.exposure_changed;
    if (e.exposure_changed) {
      ASSERT_GE(e.gain_bgr.minCoeff(), o.exposure_gain_min * (1 - o.color_shift) - 1e-9);
      ASSERT_LE(e.gain_bgr.maxCoeff(), o.exposure_gain_max * (1 + o.color_shift) + 1e-9);
    }
  }
  EXPECT_NEAR(blurred / 2000.0, 0.3, 0.04);
  EXPECT_NEAR(exposed / 2000.0, 0.2, 0.04);
  // A blurred frame is less sharp than the same frame without blur.
  const Sequence seq({});
  int i = 0;
  while (!frame_effects(o, static_cast<std::uint64_t>(i)).blurred) ++i;
  Renderer rb(o);
  const cv::Mat blurry = rb.render(seq.scene_at(i), seq.T_world_camera(i), i).color;
  o.blur_share = 0;
  o.exposure_share = 0;
  Renderer rs(o);
  const cv::Mat sharp = rs.render(seq.scene_at(i), seq.T_world_camera(i), i).color;
  auto sharpness = [](const cv::Mat& bgr) {
    cv::Mat g, lap;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    cv::Laplacian(g, lap, CV_32F);
    cv::Scalar m, sd;
    cv::meanStdDev(lap, m, sd);
    return sd[0];
  };
  EXPECT_LT(sharpness(blurry), 0.6 * sharpness(sharp));
}

TEST(SyntheticRender, RichTextureForSift) {
  for (SceneKind kind : {SceneKind::kRoom, SceneKind::kCorridor}) {
    SequenceOptions so;
    so.kind = kind;
    const Sequence seq(so);
    Renderer r(default_sensor(kind));
    for (int i : {0, seq.frames() / 2}) {
      const int n = sift_count(r.render(seq.scene_at(i), seq.T_world_camera(i), i).color);
      EXPECT_GT(n, 2000) << scene_kind_name(kind) << " frame " << i;
      std::printf("[ info ] SIFT keypoints %s frame %d: %d\n", scene_kind_name(kind), i, n);
    }
  }
}

TEST(SyntheticRender, TexturesAreConsistentAcrossViews) {
  // SIFT matches between two colour views of the corridor agree with the exact
  // geometry: the keypoint of view i, lifted with the exact depth and moved with the
  // true poses, lands on its match in view j.
  SequenceOptions so;
  so.kind = SceneKind::kCorridor;
  const Sequence seq(so);
  const SensorOptions o = default_sensor(SceneKind::kCorridor);
  Renderer r(o);
  const int i = 120, j = 123;
  const Scene si = seq.scene_at(i), sj = seq.scene_at(j);
  const Eigen::Isometry3d Ti = seq.T_world_camera(i) * o.T_color_depth.inverse();  // colour cameras
  const Eigen::Isometry3d Tj = seq.T_world_camera(j) * o.T_color_depth.inverse();
  cv::Mat gi, gj;
  cv::cvtColor(r.render(si, seq.T_world_camera(i), i).color, gi, cv::COLOR_BGR2GRAY);
  cv::cvtColor(r.render(sj, seq.T_world_camera(j), j).color, gj, cv::COLOR_BGR2GRAY);
  const cv::Mat zi = r.exact_depth(si, o.color_camera, Ti);
  auto sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> ki, kj;
  cv::Mat di, dj;
  sift->detectAndCompute(gi, cv::noArray(), ki, di);
  sift->detectAndCompute(gj, cv::noArray(), kj, dj);
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_L2).knnMatch(di, dj, knn, 2);
  const rgbdflow::PinholeCamera& c = o.color_camera;
  int matches = 0, correct = 0;
  for (const auto& m : knn) {
    if (m.size() < 2 || m[0].distance > 0.7f * m[1].distance) continue;
    const cv::Point2f a = ki[m[0].queryIdx].pt, b = kj[m[0].trainIdx].pt;
    const double z = zi.at<float>(cvRound(a.y), cvRound(a.x));
    if (z <= 0) continue;
    ++matches;
    const Eigen::Vector3d q =
        Tj.inverse() * Ti * Eigen::Vector3d((a.x - c.cx) * z / c.fx, (a.y - c.cy) * z / c.fy, z);
    const double du = c.fx * q.x() / q.z() + c.cx - b.x, dv = c.fy * q.y() / q.z() + c.cy - b.y;
    if (du * du + dv * dv < 2.0 * 2.0) ++correct;
  }
  std::printf("[ info ] corridor %d-%d: %d ratio-test matches, %.1f%% geometrically correct\n", i, j, matches,
              100.0 * correct / std::max(1, matches));
  EXPECT_GT(matches, 500);
  EXPECT_GT(correct, 0.9 * matches);
}

TEST(SyntheticBoxes, TruthMatchesRenderedBox) {
  SequenceOptions so;
  so.kind = SceneKind::kBoxes;
  so.camera_height_m = 0.4;
  const Sequence seq(so);
  EXPECT_EQ(seq.frames(), 600);
  EXPECT_TRUE(seq.boxes_at(0).empty());  // empty platform first
  const int still = so.box_empty_frames + so.box_move_frames + 5;
  const auto boxes = seq.boxes_at(still);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_TRUE(boxes[0].stationary);
  EXPECT_FALSE(seq.boxes_at(so.box_empty_frames + 2)[0].stationary);  // sliding in
  // Box top seen at the projection of its centre: depth = camera height - box height.
  SensorOptions o = exact_sensor(SceneKind::kBoxes);
  Renderer r(o);
  const Eigen::Isometry3d T = seq.T_world_camera(still);
  const RenderedFrame f = r.render(seq.scene_at(still), T, still);
  const Eigen::Vector3d top = boxes[0].T_world_box * Eigen::Vector3d(0, 0, 0.5 * boxes[0].size_m.z());
  const Eigen::Vector3d q = T.inverse() * top;
  const rgbdflow::PinholeCamera& c = o.depth_camera;
  const int u = static_cast<int>(std::lround(c.fx * q.x() / q.z() + c.cx));
  const int v = static_cast<int>(std::lround(c.fy * q.y() / q.z() + c.cy));
  EXPECT_NEAR(f.depth.at<float>(v, u), 0.4 - boxes[0].size_m.z(), 1e-6);
  EXPECT_EQ(f.depth.cols, 1280);
  EXPECT_EQ(f.color.cols, 1920);
  // Sizes differ from box to box and stay within the scene's ranges.
  const auto next = seq.boxes_at(still + seq.box_cycle_frames());
  ASSERT_EQ(next.size(), 1u);
  EXPECT_NE(next[0].size_m.x(), boxes[0].size_m.x());
  EXPECT_EQ(next[0].id, 1);
}

TEST(SyntheticBoxes, MixedModeHasPairsBorderAndNonBox) {
  SequenceOptions so;
  so.kind = SceneKind::kBoxes;
  so.box_mixed = true;
  const Sequence seq(so);
  const int cycle = seq.box_cycle_frames();
  const int still = so.box_empty_frames + so.box_move_frames + 10;
  SensorOptions o = exact_sensor(SceneKind::kBoxes);
  const rgbdflow::PinholeCamera& c = o.depth_camera;
  Renderer r(o);
  // Cycle 1: two boxes side by side, apart, both held still.
  const auto pair = seq.boxes_at(cycle + still);
  ASSERT_EQ(pair.size(), 2u);
  EXPECT_EQ(pair[0].event, BoxEvent::kPair);
  EXPECT_TRUE(pair[0].stationary && pair[1].stationary);
  const double gap = (pair[1].T_world_box.translation().y() - 0.5 * pair[1].size_m.y()) -
                     (pair[0].T_world_box.translation().y() + 0.5 * pair[0].size_m.y());
  EXPECT_NEAR(gap, 0.05 * so.camera_height_m, 1e-12);
  EXPECT_TRUE(box_fully_visible(pair[0], c, seq.T_world_camera(0)));
  EXPECT_TRUE(box_fully_visible(pair[1], c, seq.T_world_camera(0)));
  // Cycle 3: across the border of the depth image.
  const auto border = seq.boxes_at(3 * cycle + still);
  ASSERT_EQ(border.size(), 1u);
  EXPECT_EQ(border[0].event, BoxEvent::kBorder);
  EXPECT_FALSE(box_fully_visible(border[0], c, seq.T_world_camera(0)));
  // Cycle 5: an L-shape, reported as not a box; its halves have different heights.
  const int i = 5 * cycle + still;
  const auto l = seq.boxes_at(i);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_FALSE(l[0].is_box);
  const cv::Mat depth = r.render(seq.scene_at(i), seq.T_world_camera(i), i).depth;
  const Eigen::Isometry3d T_cw = seq.T_world_camera(i).inverse();
  auto depth_at = [&](const Eigen::Vector3d& p_box) {
    const Eigen::Vector3d q = T_cw * l[0].T_world_box * p_box;
    return depth.at<float>(static_cast<int>(std::lround(c.fy * q.y() / q.z() + c.cy)),
                           static_cast<int>(std::lround(c.fx * q.x() / q.z() + c.cx)));
  };
  const Eigen::Vector3d s = l[0].size_m;
  EXPECT_NEAR(depth_at({-s.x() / 4, 0, s.z() / 2}), so.camera_height_m - s.z(), 1e-5);
  EXPECT_NEAR(depth_at({s.x() / 4, 0, s.z() / 6}), so.camera_height_m - 2 * s.z() / 3, 1e-5);
  // Cycles 0, 2, 4 are single boxes.
  EXPECT_EQ(seq.boxes_at(still)[0].event, BoxEvent::kSingle);
  EXPECT_EQ(seq.boxes_at(4 * cycle + still)[0].event, BoxEvent::kSingle);
}

TEST(SyntheticRender, VisibleSurfaceSamplesAreSeen) {
  const Sequence seq({});
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < seq.frames(); i += 10) poses.push_back(seq.T_world_camera(i));
  const SensorOptions o = default_sensor(SceneKind::kRoom);
  const auto all = sample_surface(seq.static_scene(), 0.05);
  const auto seen = sample_visible_surface(seq.static_scene(), o.depth_camera, poses, 0.05, 0.1, 3.0);
  EXPECT_GT(seen.size(), all.size() / 20);
  EXPECT_LT(seen.size(), all.size());
  for (const auto& p : seen) ASSERT_LT(distance_to_surface(seq.static_scene(), p), 1e-12);
}

}  // namespace
