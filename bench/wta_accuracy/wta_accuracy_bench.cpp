// Winner-take-all accuracy on the synthetic room with a share of motion-blurred
// frames. The renderer blurs only the colour; with a real sensor the same fast motion
// also degrades the depth, so the blurred frames here also get depth from a noisier
// sensor model (sigma x `noise_factor`). A further share of frames (`noisy_share`)
// keeps sharp colour but gets depth sigma x3 (the renderer's noisy frames, as in
// examples/wta_plane_mapping.yaml): only flatness can flag those. Per frame: AHC
// planes, spectral sharpness, flatness -> Quality (wta_scorer's algorithms); gate:
// sharpness < 0.85 x running median, or flatness < 0.5 x running median. Then, with ground-truth poses:
//   TSDF fusion (vdb_fusion's TsdfVolume) weighted / weighted + gate / wta / wta + gate,
//   mesh -> Chamfer distance to the true surfaces (accuracy: mesh vertices to the
//   analytic faces; completeness: visible surface samples to the nearest vertex);
// and plane odometry ATE (rigid alignment) with and without skipping gated frames, on
// planes alone and with the SIFT-point fallback (keypoints lifted onto the planes).
//   usage: wta_accuracy_bench [frames=120] [blur_share=0.3] [noise_factor=4] [voxel_m=0.01]
//                             [noisy_share=0.15] [odometry]   (odometry: skip the fusion part)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "rgbdflow/planes/plane_points.hpp"
#include "rgbdflow/planes/plane_extraction.hpp"
#include "rgbdflow/planes/plane_fit.hpp"
#include "rgbdflow/planes/plane_motion.hpp"
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/tsdf/tsdf_volume.hpp"
#include "rgbdflow/quality/frame_quality.hpp"
#include "rgbdflow/quality/sharpness.hpp"

namespace rs = rgbdflow::synth;
namespace rp = rgbdflow::planes;
namespace rw = rgbdflow::wta;
namespace rv = rgbdflow::vdb;

namespace {

struct FrameData {
  cv::Mat depth, color;
  bool blurred = false, noisy = false;  ///< noisy: sharp colour, depth sigma x3
  Eigen::Isometry3d T_world_camera;
  rw::FrameQuality q;        ///< sharpness + flatness gate (depth error referred to 1 m)
  rw::FrameQuality q_sharp;  ///< sharpness gate only
  rw::FrameQuality q_raw;    ///< flatness with the raw RMS (no depth reference), for comparison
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
  bool skip_fusion = false;
  double noisy_share = 0.15;
  for (int a = 5; a < argc; ++a) {
    if (std::string(argv[a]) == "odometry")
      skip_fusion = true;
    else
      noisy_share = std::atof(argv[a]);
  }

  rs::SequenceOptions qo;
  qo.frames = frames;
  rs::Sequence seq(qo);
  rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  so.blur_share = blur_share;
  so.blur_px = 10;
  so.seed = 3;
  so.noisy_share = noisy_share;
  so.noisy_scale = 3;
  rs::SensorOptions noisy = so;
  noisy.noise_c0_m *= noise_factor;
  noisy.noise_c2 *= noise_factor;
  noisy.noisy_share = 0;
  rs::Renderer clean_r(so), noisy_r(noisy);
  const rgbdflow::PinholeCamera& cam = so.depth_camera;

  const rgbdflow::PinholeCamera& ccam = so.color_camera;
  rgbdflow::colour::SiftDetector sift({});
  rw::GateOptions go;
  go.min_sharpness_ratio = 0.85;
  rw::QualityGate gate_sharp(go);
  go.min_flatness_ratio = 0.5;
  rw::QualityGate gate(go);
  go.error_ref_depth_m = 0;
  rw::QualityGate gate_raw(go);
  std::vector<FrameData> fs;
  for (int i = 0; i < frames; ++i) {
    FrameData f;
    f.T_world_camera = seq.T_world_camera(i);
    const rs::FrameEffects fx = rs::frame_effects(so, static_cast<std::uint64_t>(i));
    f.blurred = fx.blurred;
    f.noisy = !fx.blurred && fx.noise_scale > 1;
    rs::Renderer& r = f.blurred ? noisy_r : clean_r;
    const rs::RenderedFrame rf = r.render(seq.scene_at(i), f.T_world_camera, static_cast<std::uint64_t>(i));
    f.depth = rf.depth;
    f.color = rf.color;
    const rp::ExtractResult e =
        rp::extract_planes(f.depth, {cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy}, {});
    std::vector<rw::PlaneArea> areas;
    std::vector<rp::PlaneGeometry> geo;
    for (const auto& p : e.planes) {
      areas.push_back({p.area_m2, p.rms_m, p.centroid.z()});
      f.planes.push_back({p.normal, p.d, p.centroid, rp::flatness(p.area_m2, p.rms_m)});
      geo.push_back({p.normal, p.d, static_cast<int>(geo.size() + 1)});
    }
    const auto kp = sift.detect(f.color);
    f.lifted = rp::lift_features(
        kp.keypoints, kp.descriptors, {ccam.width, ccam.height, ccam.fx, ccam.fy, ccam.cx, ccam.cy},
        so.T_color_depth, geo, e.labels, {cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy}, f.depth);
    const double sharpness = rw::spectral_sharpness(f.color);
    f.q = gate.evaluate(sharpness, areas);
    f.q_sharp = gate_sharp.evaluate(sharpness, areas);
    f.q_raw = gate_raw.evaluate(sharpness, areas);
    fs.push_back(std::move(f));
  }
  // Per class of frame: means of the quality terms and how many the gates catch.
  struct ClassStats {
    int n = 0, gated = 0, gated_sharp = 0, gated_raw = 0;
    double sharp = 0, err = 0, raw = 0, flat = 0, flat_raw = 0;
  };
  ClassStats cls[3];  // clean, blurred (+ depth noise), noisy depth only
  for (const auto& f : fs) {
    ClassStats& c = cls[f.blurred ? 1 : f.noisy ? 2 : 0];
    ++c.n;
    c.gated += f.q.gated, c.gated_sharp += f.q_sharp.gated, c.gated_raw += f.q_raw.gated;
    c.sharp += f.q.sharpness, c.err += f.q.rms_m, c.raw += f.q_raw.rms_m;
    c.flat += f.q.flatness_m, c.flat_raw += f.q_raw.flatness_m;
  }
  std::printf(
      "synthetic room, %d frames: %d clean, %d blurred (blur 10 px, depth noise x%.1f), %d noisy (depth "
      "noise "
      "x3, sharp colour); voxel %.3f m\n",
      frames, cls[0].n, cls[1].n, noise_factor, cls[2].n, voxel_m);
  std::printf("%-28s %6s %9s %9s %9s %9s %9s %7s %7s %7s\n", "frames", "count", "sharp", "err@1m mm",
              "RMS mm", "F", "F raw", "gate S", "gate SF", "raw SF");
  const char* cls_names[] = {"clean", "blurred + depth noise", "noisy depth (sharp colour)"};
  for (int k = 0; k < 3; ++k) {
    const ClassStats& c = cls[k];
    const double n = std::max(1, c.n);
    std::printf("%-28s %6d %9.3f %9.2f %9.2f %9.0f %9.0f %7d %7d %7d\n", cls_names[k], c.n, c.sharp / n,
                1e3 * c.err / n, 1e3 * c.raw / n, c.flat / n, c.flat_raw / n, c.gated_sharp, c.gated,
                c.gated_raw);
  }
  std::printf(
      "(gate S: sharpness < 0.85 x median; SF: or flatness < 0.5 x median; raw SF: the same with the raw "
      "RMS)\n\n");

  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < frames; i += 2) poses.push_back(fs[i].T_world_camera);
  const std::vector<Eigen::Vector3d> truth =
      rs::sample_visible_surface(seq.static_scene(), cam, poses, 0.02, so.depth_min_m, so.depth_max_m);

  struct Variant {
    const char* name;
    rv::FusionMode mode;
    int score;  ///< 0 none, 1 the scorer's score, 2 the same with the raw plane RMS (no depth reference)
    int gate;   ///< 0 none, 1 sharpness, 2 sharpness or flatness
  };
  const Variant variants[] = {{"weighted, no scorer", rv::FusionMode::kWeighted, 0, 0},
                              {"weighted + sharpness gate", rv::FusionMode::kWeighted, 0, 1},
                              {"weighted + sharpness & flatness gate", rv::FusionMode::kWeighted, 0, 2},
                              {"wta, range confidence (no scorer)", rv::FusionMode::kWta, 0, 0},
                              {"wta, scorer score, raw plane RMS", rv::FusionMode::kWta, 2, 0},
                              {"wta, scorer score", rv::FusionMode::kWta, 1, 0},
                              {"wta, score + sharpness gate", rv::FusionMode::kWta, 1, 1},
                              {"wta, score + sharpness & flatness gate", rv::FusionMode::kWta, 1, 2}};
  std::printf("%-40s %8s %9s %9s %9s %9s %8s %8s\n", "fusion (ground-truth poses)", "frames", "acc mm",
              "acc RMS", "comp mm", "complete", "Chamfer", "ms/frame");
  double chamfer_weighted = 0, chamfer_wta = 0;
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
      if ((v.gate == 1 && f.q_sharp.gated) || (v.gate == 2 && f.q.gated)) continue;
      rv::DepthObservation o;
      o.depth = f.depth;
      o.depth_camera = {cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy};
      o.T_world_camera = f.T_world_camera;
      if (v.score > 0) o.score = v.score == 1 ? f.q.score : f.q_raw.score;
      vol.integrate(o);
      ++used;
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / used;
    const Chamfer c = chamfer(vol.extract_mesh(), seq.static_scene(), truth);
    std::printf("%-40s %8d %9.2f %9.2f %9.2f %8.1f%% %8.2f %8.1f\n", v.name, used, 1e3 * c.acc_mean,
                1e3 * c.acc_rms, 1e3 * c.comp_mean, 100 * c.complete, 1e3 * c.chamfer, ms);
    if (v.mode == rv::FusionMode::kWeighted && v.gate == 0) chamfer_weighted = c.chamfer;
    if (v.mode == rv::FusionMode::kWta && v.score == 1 && v.gate == 2) chamfer_wta = c.chamfer;
  }
  if (!skip_fusion)
    std::printf("Chamfer ratio wta + sharpness & flatness gate / weighted: %.3f\n\n",
                chamfer_wta / chamfer_weighted);

  // Per pair of consecutive ungated frames, planes alone, identity prior: how exact is
  // one plane motion, and what does pruning inconsistent matches do.
  std::printf("%-40s %8s %12s %10s %10s %8s\n", "plane motion, consecutive ungated pairs", "valid",
              "t err RMS mm", "t max mm", "R RMS deg", "pruned");
  for (bool prune : {false, true}) {
    rp::MotionOptions mo;
    mo.prior_weight = 0;  // planes alone
    mo.prune_matches = prune;
    int pairs = 0, valid = 0, pruned = 0;
    double st2 = 0, sr2 = 0, tmax = 0;
    for (int i = 1; i < frames; ++i) {
      if (fs[i].q.gated || fs[i - 1].q.gated) continue;
      ++pairs;
      const auto m =
          rp::estimate_plane_motion(fs[i - 1].planes, fs[i].planes, Eigen::Isometry3d::Identity(), mo);
      if (!m.valid) continue;
      ++valid;
      pruned += static_cast<int>(
          rp::match_planes(fs[i - 1].planes, fs[i].planes, Eigen::Isometry3d::Identity(), mo).size() -
          m.matches.size());
      const Eigen::Isometry3d e =
          (fs[i - 1].T_world_camera.inverse() * fs[i].T_world_camera).inverse() * m.T_ref_cur;
      st2 += e.translation().squaredNorm();
      tmax = std::max(tmax, e.translation().norm());
      const double r = Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI;
      sr2 += r * r;
    }
    std::printf("%-40s %4d/%-3d %12.2f %10.2f %10.3f %8d\n", prune ? "pruning on" : "pruning off", valid,
                pairs, 1e3 * std::sqrt(st2 / std::max(1, valid)), 1e3 * tmax,
                std::sqrt(sr2 / std::max(1, valid)), pruned);
  }
  std::printf("\n");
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
    rp::PlaneOdometry odo(mo, {true, 5, 3});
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
