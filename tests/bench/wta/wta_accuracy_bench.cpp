// Winner-take-all accuracy on the synthetic room with a share of motion-blurred
// frames. The renderer blurs only the colour; with a real sensor the same fast motion
// also degrades the depth, so the blurred frames here also get depth from a noisier
// sensor model (sigma x `noise_factor`). Per frame: AHC planes, spectral sharpness,
// flatness -> Quality (wta_scorer's algorithms). Then, with ground-truth poses:
//   TSDF fusion (vdb_fusion's TsdfVolume) weighted / weighted + gate / wta / wta + gate,
//   mesh -> Chamfer distance to the true surfaces (accuracy: mesh vertices to the
//   analytic faces; completeness: visible surface samples to the nearest vertex);
// and plane odometry ATE (rigid alignment) with and without skipping gated frames, on
// planes alone and with the SIFT-point fallback (keypoints lifted onto the planes).
//   usage: wta_accuracy_bench [frames=120] [blur_share=0.3] [noise_factor=4] [voxel_m=0.01] [odometry]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "plane_odometry/algo/plane_points.hpp"
#include "planes/algo/plane_extraction.hpp"
#include "planes/algo/plane_fit.hpp"
#include "planes/algo/plane_motion.hpp"
#include "sift_features.hpp"
#include "synthetic_render.hpp"
#include "vdb_fusion/algo/tsdf_volume.hpp"
#include "wta_scorer/algo/frame_quality.hpp"
#include "wta_scorer/algo/sharpness.hpp"

namespace rs = rgbdflow::synth;
namespace rp = rgbdflow::planes;
namespace rw = rgbdflow::wta;
namespace rv = rgbdflow::vdb;

namespace {

struct FrameData {
  cv::Mat depth, color;
  bool blurred = false;
  Eigen::Isometry3d T_world_camera;
  rw::FrameQuality q;
  std::vector<rp::PlaneObservation> planes;
  rp::LiftedFeatures lifted;  ///< SIFT keypoints on the planes
};

struct Chamfer {
  double acc_mean = 0, acc_rms = 0, comp_mean = 0, complete = 0, chamfer = 0;
  std::size_t vertices = 0;
};

// Nearest-vertex queries on a hash grid (cell = radius).
class VertexGrid {
 public:
  VertexGrid(const std::vector<Eigen::Vector3f>& v, double cell) : cell_(cell), v_(v) {
    for (std::size_t i = 0; i < v.size(); ++i) grid_[key(v[i].cast<double>())].push_back(static_cast<int>(i));
  }
  double nearest(const Eigen::Vector3d& p) const {
    double best = cell_;
    const Eigen::Vector3i c = (p / cell_).array().floor().cast<int>();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid_.find(pack(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid_.end()) continue;
          for (int i : it->second) best = std::min(best, (v_[i].cast<double>() - p).norm());
        }
    return best;
  }

 private:
  static std::uint64_t pack(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + (1 << 20)) << 42) |
           (static_cast<std::uint64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(c.z() + (1 << 20));
  }
  std::uint64_t key(const Eigen::Vector3d& p) const { return pack((p / cell_).array().floor().cast<int>()); }
  double cell_;
  const std::vector<Eigen::Vector3f>& v_;
  std::unordered_map<std::uint64_t, std::vector<int>> grid_;
};

Chamfer chamfer(const rv::Mesh& mesh, const rs::Scene& scene, const std::vector<Eigen::Vector3d>& truth) {
  Chamfer c;
  c.vertices = mesh.vertices.size();
  double s = 0, s2 = 0;
  for (const auto& v : mesh.vertices) {
    const double d = rs::distance_to_surface(scene, v.cast<double>());
    s += d, s2 += d * d;
  }
  c.acc_mean = s / static_cast<double>(mesh.vertices.size());
  c.acc_rms = std::sqrt(s2 / static_cast<double>(mesh.vertices.size()));
  VertexGrid g(mesh.vertices, 0.05);
  double cs = 0;
  int within = 0;
  for (const auto& p : truth) {
    const double d = g.nearest(p);
    cs += d;
    within += d < 0.02 ? 1 : 0;
  }
  c.comp_mean = cs / static_cast<double>(truth.size());
  c.complete = static_cast<double>(within) / static_cast<double>(truth.size());
  c.chamfer = 0.5 * (c.acc_mean + c.comp_mean);
  return c;
}

double ate_rmse(const std::vector<Eigen::Vector3d>& gt, const std::vector<Eigen::Vector3d>& est) {
  if (gt.size() < 3) return NAN;
  Eigen::Matrix3Xd A(3, est.size()), B(3, gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i)
    A.col(static_cast<Eigen::Index>(i)) = est[i], B.col(static_cast<Eigen::Index>(i)) = gt[i];
  const Eigen::Matrix4d T = Eigen::umeyama(A, B, false);
  double s = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const Eigen::Vector3d e = T.topLeftCorner<3, 3>() * est[i] + T.topRightCorner<3, 1>() - gt[i];
    s += e.squaredNorm();
  }
  return std::sqrt(s / static_cast<double>(gt.size()));
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 120;
  const double blur_share = argc > 2 ? std::atof(argv[2]) : 0.3;
  const double noise_factor = argc > 3 ? std::atof(argv[3]) : 4.0;
  const double voxel_m = argc > 4 ? std::atof(argv[4]) : 0.01;

  rs::SequenceOptions qo;
  qo.frames = frames;
  rs::Sequence seq(qo);
  rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  so.blur_share = blur_share;
  so.blur_px = 10;
  so.seed = 3;
  rs::SensorOptions noisy = so;
  noisy.noise_c0_m *= noise_factor;
  noisy.noise_c2 *= noise_factor;
  rs::Renderer clean_r(so), noisy_r(noisy);
  const rs::Camera& cam = so.depth_camera;

  const rs::Camera& ccam = so.color_camera;
  rgbdflow::colour::SiftDetector sift({});
  rw::GateOptions go;
  go.min_sharpness_ratio = 0.85;
  rw::QualityGate gate(go);
  std::vector<FrameData> fs;
  int blurred = 0, gated = 0, gated_blurred = 0;
  for (int i = 0; i < frames; ++i) {
    FrameData f;
    f.T_world_camera = seq.T_world_camera(i);
    f.blurred = rs::frame_effects(so, static_cast<std::uint64_t>(i)).blurred;
    rs::Renderer& r = f.blurred ? noisy_r : clean_r;
    const rs::RenderedFrame rf = r.render(seq.scene_at(i), f.T_world_camera, static_cast<std::uint64_t>(i));
    f.depth = rf.depth;
    f.color = rf.color;
    const rp::ExtractResult e = rp::extract_planes(f.depth, {cam.fx, cam.fy, cam.cx, cam.cy}, {});
    std::vector<rw::PlaneArea> areas;
    std::vector<rp::PlaneGeometry> geo;
    for (const auto& p : e.planes) {
      areas.push_back({p.area_m2, p.rms_m});
      f.planes.push_back({p.normal, p.d, p.centroid, rp::flatness(p.area_m2, p.rms_m)});
      geo.push_back({p.normal, p.d, static_cast<int>(geo.size() + 1)});
    }
    const auto kp = sift.detect(f.color);
    f.lifted = rp::lift_features(kp.keypoints, kp.descriptors, {ccam.fx, ccam.fy, ccam.cx, ccam.cy},
                                 so.T_color_depth, geo, e.labels, {cam.fx, cam.fy, cam.cx, cam.cy}, f.depth);
    f.q = gate.evaluate(rw::spectral_sharpness(f.color), areas);
    blurred += f.blurred, gated += f.q.gated, gated_blurred += f.blurred && f.q.gated;
    fs.push_back(std::move(f));
  }
  double sharp_b = 0, sharp_s = 0, rms_b = 0, rms_s = 0;
  for (const auto& f : fs)
    (f.blurred ? sharp_b : sharp_s) += f.q.sharpness, (f.blurred ? rms_b : rms_s) += f.q.rms_m;
  std::printf(
      "synthetic room, %d frames, %d blurred (blur 10 px, depth noise x%.1f on those), voxel %.3f m\n",
      frames, blurred, noise_factor, voxel_m);
  std::printf(
      "scorer: mean sharpness sharp %.3f / blurred %.3f; mean plane RMS sharp %.2f mm / blurred %.2f mm\n",
      sharp_s / (frames - blurred), sharp_b / std::max(1, blurred), 1e3 * rms_s / (frames - blurred),
      1e3 * rms_b / std::max(1, blurred));
  std::printf(
      "gate (sharpness < 0.85 x running median): %d gated, %d of them blurred; %d of %d blurred gated\n\n",
      gated, gated_blurred, gated_blurred, blurred);

  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < frames; i += 2) poses.push_back(fs[i].T_world_camera);
  const std::vector<Eigen::Vector3d> truth =
      rs::sample_visible_surface(seq.static_scene(), cam, poses, 0.02, so.depth_min_m, so.depth_max_m);

  struct Variant {
    const char* name;
    rv::FusionMode mode;
    bool use_score, use_gate;
  };
  const Variant variants[] = {{"weighted, no scorer", rv::FusionMode::kWeighted, false, false},
                              {"weighted + gate", rv::FusionMode::kWeighted, false, true},
                              {"wta, range confidence (no scorer)", rv::FusionMode::kWta, false, false},
                              {"wta, scorer score", rv::FusionMode::kWta, true, false},
                              {"wta, scorer score + gate", rv::FusionMode::kWta, true, true}};
  std::printf("%-36s %8s %9s %9s %9s %9s %8s %8s\n", "fusion (ground-truth poses)", "frames", "acc mm",
              "acc RMS", "comp mm", "complete", "Chamfer", "ms/frame");
  double chamfer_weighted = 0, chamfer_wta = 0;
  const bool skip_fusion = argc > 5 && std::string(argv[5]) == "odometry";  // 5th argument: odometry only
  for (const Variant& v : variants) {
    if (skip_fusion) break;
    rv::TsdfOptions to;
    to.voxel_m = voxel_m;
    to.truncation_m = 4 * voxel_m;
    to.mode = v.mode;
    to.color = false;
    rv::TsdfVolume vol(to);
    int used = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& f : fs) {
      if (v.use_gate && f.q.gated) continue;
      rv::DepthObservation o;
      o.depth = f.depth;
      o.depth_camera = {cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy};
      o.T_world_camera = f.T_world_camera;
      if (v.use_score) o.score = f.q.score;
      vol.integrate(o);
      ++used;
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / used;
    const Chamfer c = chamfer(vol.extract_mesh(), seq.static_scene(), truth);
    std::printf("%-36s %8d %9.2f %9.2f %9.2f %8.1f%% %8.2f %8.1f\n", v.name, used, 1e3 * c.acc_mean,
                1e3 * c.acc_rms, 1e3 * c.comp_mean, 100 * c.complete, 1e3 * c.chamfer, ms);
    if (v.mode == rv::FusionMode::kWeighted && !v.use_gate) chamfer_weighted = c.chamfer;
    if (v.mode == rv::FusionMode::kWta && v.use_score && v.use_gate) chamfer_wta = c.chamfer;
  }
  std::printf("Chamfer ratio wta+gate / weighted: %.3f\n\n", chamfer_wta / chamfer_weighted);

  std::printf("%-40s %8s %9s %9s\n", "plane odometry (keyframe every 5)", "valid", "ATE mm", "ms/frame");
  struct OdoVariant {
    const char* name;
    bool use_gate, use_prior, use_points;
  };
  const OdoVariant odo_variants[] = {{"3 planes, all frames (no scorer)", false, false, false},
                                     {"3 planes, skipping gated frames", true, false, false},
                                     {"+ prior axis, skipping gated", true, true, false},
                                     {"+ SIFT points, all frames", false, false, true},
                                     {"+ SIFT points, skipping gated", true, false, true}};
  rgbdflow::colour::MatchOptions pm;
  pm.algorithm = rgbdflow::colour::MatchAlgorithm::kBruteForce;
  for (const OdoVariant& v : odo_variants) {
    rp::MotionOptions mo;
    mo.prior_weight = v.use_prior ? 0.01 : 0.0;
    rp::PlaneOdometry odo(mo, true, 5, 3);
    std::vector<Eigen::Vector3d> gt, est;
    std::map<std::string, int> reasons;
    const Eigen::Isometry3d T0 = fs[0].T_world_camera;
    const rp::LiftedFeatures* ref_pts = nullptr;
    int point_frames = 0;
    std::size_t point_matches = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& f : fs) {
      const bool skip = v.use_gate && f.q.gated;
      std::vector<rp::PointMatch> pts;
      if (v.use_points && ref_pts && !skip) pts = rp::match_lifted(*ref_pts, f.lifted, pm);
      point_matches += pts.size();
      const auto st = odo.track(f.planes, skip, pts.empty() ? nullptr : &pts);
      if (v.use_points && odo.reference_changed() && !skip) ref_pts = &f.lifted;
      if (!st.valid) {
        ++reasons[st.status.substr(0, st.status.find(" ("))];
        continue;
      }
      point_frames += st.motion.point_dof > 0 ? 1 : 0;
      est.push_back(st.T_world_camera.translation());
      gt.push_back((T0.inverse() * f.T_world_camera).translation());
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / frames;
    std::printf("%-40s %5zu/%-3d %9.2f %9.2f\n", v.name, est.size(), frames, 1e3 * ate_rmse(gt, est), ms);
    if (v.use_points) {
      std::size_t lifted = 0;
      for (const auto& f : fs) lifted += f.lifted.size();
      std::printf(
          "    %d frames tracked through the point fallback; per frame %zu keypoints on planes, %zu "
          "matched\n",
          point_frames, lifted / fs.size(), point_matches / fs.size());
    }
    for (const auto& [why, n] : reasons) std::printf("    rejected %3d: %s\n", n, why.c_str());
  }
  return 0;
}
