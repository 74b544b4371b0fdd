// The far field of the enhanced-mapping map: sensor depth only, + sparse SFM points
// (the main job today), + dense stereo (dense_stereo -> vdb_fusion `stereo`), measured
// on one run of examples/enhanced_rgbd_mapping.yaml per sequence (in-process, the real
// plugins) with extra fusion nodes side by side, each fed the same frames and poses:
//   depth      vdb_fusion { frame, pose: trajectory.pose }
//   sparse     the main job's `fuse` (+ trajectory.sfm_points)
//   dense      + stereo.depth (dense_stereo on camera.frame + trajectory.pose)
//   dense_only frame, pose, stereo.depth (no sparse points)
//   gt_depth / gt_dense   the same with ground-truth poses (gt.pose): the stereo method
//                         without the trajectory's error
// Band beyond the depth range (synthetic: 3-8 m along the depth camera's z; kitchen: 2-8 m):
// the true surface seen by some frame within [0.1, 8] m but by none within the depth
// range. Truth: synthetic exact (sample_visible_surface at 2 cm, distance_to_surface);
// kitchen: a reference mesh fused from the full-range depth (8 m) with ground-truth poses,
// a vertex in the band if no frame sees it unoccluded within the depth range.
//   completeness  share of band truth samples within 2 voxels of a mesh vertex
//   accuracy      mean distance of the band's mesh vertices to the truth (synthetic:
//                 exact surfaces; kitchen: nearest reference vertex). A mesh vertex
//                 belongs to the band when its nearest truth sample (within 0.3 m) is a
//                 band sample, or when none is within 0.3 m (an outlier off every
//                 surface seen from within 8 m).
//   within the depth range: the same two figures and Chamfer = their mean (the
//                 "no loss" check).
// Time per keyframe pair: thread CPU time of plane_sweep with OpenCV on one thread,
// re-run after the graph on up to 12 of the pairs the node formed (same images, poses).
//
//   bench_stereo [--only corridor|room|kitchen-50|kitchen-300] [--data DIR] [--threads N]
//                [--set node.param=value]...
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <opencv2/core.hpp>

#include "dense_stereo/algo/plane_sweep.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/render.hpp"

using namespace rgbdflow;

namespace {

constexpr double kVoxel = 0.02;
constexpr double kFar = 8.0;
constexpr double kSearch = 0.3;  ///< nearest-truth search radius [m]

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Uniform hash grid for nearest-point queries with a search radius.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& pts, double cell) : pts_(pts), cell_(cell) {
    for (std::size_t i = 0; i < pts_.size(); ++i)
      cells_[key(cell_of(pts_[i]))].push_back(static_cast<int>(i));
  }
  /// Index of the nearest point within max_r, or -1; *dist its distance.
  int nearest(const Eigen::Vector3d& q, double max_r, double* dist) const {
    const Eigen::Vector3i c = cell_of(q);
    int best = -1;
    double bd2 = max_r * max_r;
    const int rings = static_cast<int>(std::ceil(max_r / cell_));
    for (int k = 0; k <= rings; ++k) {
      if (best >= 0 && std::sqrt(bd2) <= (k - 1) * cell_) break;  // unvisited rings are farther
      for (int x = -k; x <= k; ++x)
        for (int y = -k; y <= k; ++y)
          for (int z = -k; z <= k; ++z) {
            if (std::max({std::abs(x), std::abs(y), std::abs(z)}) != k) continue;
            const auto it = cells_.find(key(c + Eigen::Vector3i(x, y, z)));
            if (it == cells_.end()) continue;
            for (int i : it->second) {
              const double d2 = (pts_[static_cast<std::size_t>(i)] - q).squaredNorm();
              if (d2 < bd2) {
                bd2 = d2;
                best = i;
              }
            }
          }
    }
    if (dist) *dist = std::sqrt(bd2);
    return best;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + (1 << 20)) << 42) |
           (static_cast<std::uint64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(c.z() + (1 << 20));
  }
  const std::vector<Eigen::Vector3d>& pts_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

/// The truth of one sequence: surface samples, each labelled near (seen within the
/// depth range) or band, and a distance function for mesh vertices.
struct Truth {
  std::vector<Eigen::Vector3d> samples;
  std::vector<char> band;  ///< per sample
  std::function<double(const Eigen::Vector3d&)> distance;
};

struct Figures {
  double band_completeness = -1, band_accuracy_m = -1;
  double near_completeness = -1, near_accuracy_m = -1, near_chamfer_m = -1;
  std::size_t band_vertices = 0, vertices = 0;
};

Figures measure(const TriangleMesh& mesh, const Truth& truth) {
  Figures f;
  std::vector<Eigen::Vector3d> verts;
  verts.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) verts.push_back(v.cast<double>());
  f.vertices = verts.size();
  const PointGrid vgrid(verts, 0.05);
  const PointGrid tgrid(truth.samples, 0.05);
  // completeness (and the near part's truth -> mesh distance, capped at kSearch)
  std::size_t nb = 0, nb_hit = 0, nn = 0, nn_hit = 0;
  double near_t2m = 0;
  for (std::size_t i = 0; i < truth.samples.size(); ++i) {
    double d = 0;
    const bool found = vgrid.nearest(truth.samples[i], kSearch, &d) >= 0;
    const bool hit = found && d <= 2 * kVoxel;
    if (truth.band[i]) {
      ++nb;
      nb_hit += hit;
    } else {
      ++nn;
      nn_hit += hit;
      near_t2m += found ? d : kSearch;
    }
  }
  // accuracy
  double band_sum = 0, near_sum = 0;
  std::size_t near_v = 0;
  for (const auto& v : verts) {
    double d = 0;
    const int j = tgrid.nearest(v, kSearch, &d);
    const bool is_band = j < 0 || truth.band[static_cast<std::size_t>(j)];
    const double e = truth.distance(v);
    if (is_band) {
      band_sum += e;
      ++f.band_vertices;
    } else {
      near_sum += e;
      ++near_v;
    }
  }
  if (nb) f.band_completeness = static_cast<double>(nb_hit) / static_cast<double>(nb);
  if (f.band_vertices) f.band_accuracy_m = band_sum / static_cast<double>(f.band_vertices);
  if (nn) f.near_completeness = static_cast<double>(nn_hit) / static_cast<double>(nn);
  if (near_v) f.near_accuracy_m = near_sum / static_cast<double>(near_v);
  if (nn && near_v) f.near_chamfer_m = 0.5 * (f.near_accuracy_m + near_t2m / static_cast<double>(nn));
  return f;
}

struct Taps {
  std::mutex m;
  std::map<std::uint64_t, cv::Mat> color;  ///< seq -> colour image (kept for the timing pass)
  std::map<std::uint64_t, Eigen::Isometry3d> gt;
  std::map<std::uint64_t, Eigen::Isometry3d> pose;  ///< trajectory.pose (valid only)
  std::map<std::uint64_t, cv::Mat> small_depth;     ///< quarter-res depth (kitchen visibility)
  PinholeCamera depth_camera, color_camera;
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  std::map<std::string, TriangleMesh> meshes;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> pairs;  ///< stereo (ref, src)
};

struct RunOut {
  bool ok = false;
  std::string error;
  double seconds = 0;
  std::size_t stereo_pairs = 0;
  std::int64_t warnings = 0;
};

RunOut run_graph(const std::string& name, const std::string& yaml, const std::vector<std::string>& overrides,
                 Taps& taps, const std::vector<std::string>& mesh_nodes, bool keep_color, bool keep_depth,
                 int threads) {
  RunOut out;
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  lo.overrides = overrides;
  GraphDef graph;
  try {
    graph = load_graph_string(yaml, registry, lo, "bench_stereo");
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  ExecutorOptions eo;
  eo.threads = threads;
  eo.output_dir = (std::filesystem::temp_directory_path() / ("rgbdflow_bench_stereo_" + name)).string();
  std::filesystem::create_directories(eo.output_dir);
  eo.enable_extensions = false;
  eo.taps.push_back({"camera.frame", [&, keep_color, keep_depth](const Packet& p) {
                       const auto f = p.as<RgbdFrame>();
                       std::lock_guard<std::mutex> l(taps.m);
                       const std::uint64_t s = p.header().seq;
                       if (f->T_world_camera_gt) taps.gt[s] = *f->T_world_camera_gt;
                       taps.depth_camera = f->depth_camera;
                       taps.color_camera = f->color_camera;
                       taps.T_color_depth = f->T_color_depth;
                       if (keep_color) taps.color[s] = f->color;
                       if (keep_depth) {
                         cv::Mat q(f->depth.rows / 4, f->depth.cols / 4, CV_32F);
                         for (int v = 0; v < q.rows; ++v)
                           for (int u = 0; u < q.cols; ++u)
                             q.at<float>(v, u) = f->depth.at<float>(4 * v, 4 * u);
                         taps.small_depth[s] = q;
                       }
                     }});
  for (const auto& n : mesh_nodes)
    eo.taps.push_back({n + ".mesh", [&taps, n](const Packet& p) {
                         std::lock_guard<std::mutex> l(taps.m);
                         taps.meshes[n] = *p.as<TriangleMesh>();
                       }});
  if (keep_color) {
    eo.taps.push_back({"trajectory.pose", [&](const Packet& p) {
                         const auto q = p.as<PoseStamped>();
                         std::lock_guard<std::mutex> l(taps.m);
                         if (q->valid) taps.pose[p.header().seq] = q->T_world_camera;
                       }});
    eo.taps.push_back({"stereo.depth", [&](const Packet& p) {
                         const auto d = p.as<StereoDepth>();
                         std::lock_guard<std::mutex> l(taps.m);
                         taps.pairs.emplace_back(d->ref_seq, d->src_seq);
                       }});
  }
  const auto t0 = std::chrono::steady_clock::now();
  RunResult rr;
  try {
    Executor ex(graph, registry, eo);
    rr = ex.run();
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rr.status != RunStatus::kOk) {
    out.error = rr.error;
    return out;
  }
  out.ok = true;
  out.stereo_pairs = taps.pairs.size();
  return out;
}

/// Extra nodes appended to the main job (the `nodes:` map is the last block of the file).
std::string extra_nodes(double depth_max_m) {
  const std::string fuse_params =
      "    params: { voxel_m: 0.02, truncation_m: 0.08, depth_max_m: " + std::to_string(depth_max_m) +
      ", vdb_file: \"\", mesh_file: \"\", preview_file: \"\" }\n";
  return "\n  stereo:\n    type: dense_stereo\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: trajectory.pose }\n"
         "  stereo_gt:\n    type: dense_stereo\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: gt.pose }\n"
         "  fuse_depth:\n    type: vdb_fusion\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: trajectory.pose }\n" +
         fuse_params +
         "  fuse_dense:\n    type: vdb_fusion\n"
         "    inputs:\n      frame: { from: camera.frame, queue: 40 }\n      pose: trajectory.pose\n"
         "      points: trajectory.sfm_points\n      stereo: stereo.depth\n" +
         fuse_params +
         "  fuse_dense_only:\n    type: vdb_fusion\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: trajectory.pose, stereo: "
         "stereo.depth }\n" +
         fuse_params +
         "  fuse_gt_depth:\n    type: vdb_fusion\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: gt.pose }\n" +
         fuse_params +
         "  fuse_gt_dense:\n    type: vdb_fusion\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: gt.pose, stereo: stereo_gt.depth "
         "}\n" +
         fuse_params;
}

double thread_cpu_pairs_ms(Taps& taps, const stereo::SweepOptions& o, int n_max, int* n_timed) {
  std::vector<double> ms;
  for (const auto& [r, s] : taps.pairs) {
    if (static_cast<int>(ms.size()) >= n_max) break;
    if (!taps.color.count(r) || !taps.color.count(s) || !taps.pose.count(r) || !taps.pose.count(s)) continue;
    const PinholeCamera& c = taps.color_camera;
    const stereo::Camera cam{c.width, c.height, c.fx, c.fy, c.cx, c.cy};
    const Eigen::Isometry3d Tdc = taps.T_color_depth.inverse();
    const stereo::View a{taps.color[r], cam, taps.pose[r] * Tdc}, b{taps.color[s], cam, taps.pose[s] * Tdc};
    const stereo::SweepResult res = stereo::plane_sweep(a, b, o);
    if (res.ok) ms.push_back(res.cpu_ms);
  }
  *n_timed = static_cast<int>(ms.size());
  if (ms.empty()) return -1;
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

struct Case {
  std::string name;
  std::string camera;  ///< the camera block
  double depth_max_m;
  std::vector<std::string> overrides;
  bool synthetic;
  synth::SceneKind kind = synth::SceneKind::kCorridor;
  std::string path;
};

const char* kConfigs[][2] = {{"fuse_depth", "sensor depth only"},
                             {"fuse", "+ sparse SFM points (main job)"},
                             {"fuse_dense", "+ sparse + dense stereo"},
                             {"fuse_dense_only", "sensor + dense stereo (no sparse)"},
                             {"fuse_gt_depth", "GT poses: sensor depth only"},
                             {"fuse_gt_dense", "GT poses: sensor + dense stereo"}};

}  // namespace

int main(int argc, char** argv) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string graph_file =
      std::string(src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT) + "/examples/enhanced_rgbd_mapping.yaml";
  std::string data =
      std::getenv("RGBDFLOW_TEST_DATA") ? std::getenv("RGBDFLOW_TEST_DATA") : "/work/shared/data";
  std::string only;
  int threads = 2;
  std::vector<std::string> extra;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--data") data = argv[i + 1];
    if (a == "--only") only = argv[i + 1];
    if (a == "--threads") threads = std::atoi(argv[i + 1]);
    if (a == "--set") extra.push_back(argv[i + 1]);
  }
  const std::string yaml = read_file(graph_file);
  const std::string cam_block =
      "    type: synthetic_rgbd\n    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }\n";
  if (yaml.find(cam_block) == std::string::npos) {
    std::fprintf(stderr, "the camera block of %s changed; update the benchmark\n", graph_file.c_str());
    return 1;
  }
  // kitchen: the parameters bench_mapping_accuracy uses for kitchen-50 (colour front end),
  // the depth range at 2 m, and stereo pairs within the short kitchen paths.
  const std::vector<std::string> kitchen = {
      "sift.contrast_threshold=0.02", "tri.min_common_tracks=8",     "pauta.max_relative_sigma=0.5",
      "tri.max_range_sigma=0",        "fuse.depth_max_m=2.0",        "stereo.min_baseline_m=0.2",
      "stereo.max_depth_m=5.0",       "stereo.max_rel_sigma=0.03",   "stereo_gt.min_baseline_m=0.2",
      "stereo_gt.max_depth_m=5.0",    "stereo_gt.max_rel_sigma=0.03"};
  std::vector<Case> cases = {
      {"corridor",
       "    type: synthetic_rgbd\n    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }\n",
       3.0,
       {},
       true,
       synth::SceneKind::kCorridor,
       ""},
      {"room",
       "    type: synthetic_rgbd\n    params: { scene: room, depth_max_m: 3.0, seed: 7 }\n",
       3.0,
       {},
       true,
       synth::SceneKind::kRoom,
       ""}};
  for (const char* k : {"kitchen-50", "kitchen-300"}) {
    const std::string p = data + "/" + k;
    if (!std::filesystem::exists(p)) {
      std::printf("(%s not found under %s: skipped)\n", k, data.c_str());
      continue;
    }
    cases.push_back({k, "    type: tum_rgbd\n    params: { path: \"" + p + "\", depth_max_m: 2.0 }\n", 2.0,
                     kitchen, false, synth::SceneKind::kRoom, p});
  }

  struct Row {
    std::string seq, config;
    Figures f;
  };
  std::vector<Row> rows;
  std::vector<std::string> notes;
  for (const Case& c : cases) {
    if (!only.empty() && c.name != only) continue;
    std::string g = yaml;
    g.replace(g.find(cam_block), cam_block.size(), c.camera);
    g += extra_nodes(c.depth_max_m);
    std::vector<std::string> ov = c.overrides;
    ov.insert(ov.end(), extra.begin(), extra.end());
    std::fprintf(stderr, "running %s ...\n", c.name.c_str());
    Taps taps;
    std::vector<std::string> mesh_nodes;
    for (const auto& cfg : kConfigs) mesh_nodes.push_back(cfg[0]);
    const RunOut r = run_graph(c.name, g, ov, taps, mesh_nodes, true, !c.synthetic, threads);
    if (!r.ok) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), r.error.c_str());
      notes.push_back(c.name + ": run failed: " + r.error);
      continue;
    }
    // truth
    Truth truth;
    std::vector<Eigen::Isometry3d> gt;
    for (const auto& [s, T] : taps.gt) gt.push_back(T);
    std::unique_ptr<PointGrid> ref_grid;
    std::vector<Eigen::Vector3d> ref_pts;
    if (c.synthetic) {
      synth::SequenceOptions so;
      so.kind = c.kind;
      const synth::Sequence seq(so);
      const synth::Scene& scene = seq.static_scene();
      const synth::SensorOptions sensor = synth::default_sensor(c.kind);
      const auto all = synth::sample_visible_surface(scene, sensor.depth_camera, gt, kVoxel, 0.1, kFar, 2);
      const auto near =
          synth::sample_visible_surface(scene, sensor.depth_camera, gt, kVoxel, 0.1, c.depth_max_m, 2);
      std::unordered_set<std::uint64_t> near_keys;
      auto k = [](const Eigen::Vector3d& p) {
        return std::hash<long long>()(std::llround(p.x() * 1e4)) * 31 ^
               std::hash<long long>()(std::llround(p.y() * 1e4)) * 17 ^
               std::hash<long long>()(std::llround(p.z() * 1e4));
      };
      for (const auto& p : near) near_keys.insert(k(p));
      truth.samples = all;
      truth.band.resize(all.size());
      for (std::size_t i = 0; i < all.size(); ++i) truth.band[i] = !near_keys.count(k(all[i]));
      truth.distance = [scene](const Eigen::Vector3d& p) { return synth::distance_to_surface(scene, p); };
    } else {
      // reference: full-range depth, ground-truth poses
      std::fprintf(stderr, "  reference map of %s ...\n", c.name.c_str());
      const std::string ref_yaml =
          "graph: reference\nnodes:\n  camera:\n    type: tum_rgbd\n    params: { path: \"" + c.path +
          "\", depth_max_m: 8.0 }\n  ref:\n    type: vdb_fusion\n"
          "    inputs: { frame: camera.frame }\n"
          "    params: { voxel_m: 0.02, truncation_m: 0.08, depth_max_m: 8.0, vdb_file: \"\", "
          "mesh_file: \"\", preview_file: \"\" }\n";
      Taps rt;
      const RunOut rr = run_graph(c.name + "_reference", ref_yaml, {}, rt, {"ref"}, false, false, threads);
      if (!rr.ok) {
        notes.push_back(c.name + ": reference failed: " + rr.error);
        continue;
      }
      for (const auto& v : rt.meshes["ref"].vertices) ref_pts.push_back(v.cast<double>());
      // near: seen unoccluded within the depth range by some frame (quarter-res depth)
      const PinholeCamera q =
          taps.depth_camera.scaled(taps.depth_camera.width / 4, taps.depth_camera.height / 4);
      truth.band.assign(ref_pts.size(), 1);
      for (const auto& [s, T] : taps.gt) {
        const Eigen::Isometry3d T_cw = T.inverse();
        const cv::Mat& d = taps.small_depth[s];
        for (std::size_t i = 0; i < ref_pts.size(); ++i) {
          if (!truth.band[i]) continue;
          const Eigen::Vector3d p = T_cw * ref_pts[i];
          if (p.z() < 0.1 || p.z() > c.depth_max_m) continue;
          const Eigen::Vector2d px = q.project(p);
          const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
          if (u < 0 || v < 0 || u >= d.cols || v >= d.rows) continue;
          const float z = d.at<float>(v, u);
          if (z > 0 && std::abs(z - p.z()) < 0.1) truth.band[i] = 0;
        }
      }
      truth.samples = ref_pts;
      ref_grid = std::make_unique<PointGrid>(ref_pts, 0.05);
      PointGrid* rg = ref_grid.get();
      truth.distance = [rg](const Eigen::Vector3d& p) {
        double d = kSearch;
        rg->nearest(p, kSearch, &d);
        return d;
      };
    }
    std::size_t nb = 0;
    for (char b : truth.band) nb += b;
    // timing: plane_sweep on one OpenCV thread
    stereo::SweepOptions so;
    if (!c.synthetic) {
      so.max_depth_m = 5.0;
      so.max_rel_sigma = 0.03;
    }
    const int cv_threads = cv::getNumThreads();
    cv::setNumThreads(1);
    int timed = 0;
    const double ms = thread_cpu_pairs_ms(taps, so, 12, &timed);
    cv::setNumThreads(cv_threads);
    char buf[512];
    std::snprintf(
        buf, sizeof buf,
        "%s: %zu frames, %zu stereo pairs (main-job poses), truth %zu samples (%zu in the band), run %.0f s "
        "wall (under load); plane_sweep median %.1f ms CPU per pair over %d pairs (one core)",
        c.name.c_str(), taps.gt.size(), r.stereo_pairs, truth.samples.size(), nb, r.seconds, ms, timed);
    notes.push_back(buf);
    for (const auto& cfg : kConfigs) {
      const auto it = taps.meshes.find(cfg[0]);
      if (it == taps.meshes.end()) continue;
      rows.push_back({c.name, cfg[1], measure(it->second, truth)});
    }
  }
  std::printf("\n# Far field: sensor depth, sparse SFM points, dense stereo (bench_stereo)\n\n");
  std::printf(
      "| sequence | map | band completeness (<= 2 voxels) | band accuracy mm | band vertices | in range: "
      "completeness | in range: accuracy mm | in range: Chamfer mm |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows)
    std::printf("| %s | %s | %.1f %% | %.1f | %zu | %.1f %% | %.2f | %.2f |\n", r.seq.c_str(),
                r.config.c_str(), 100 * r.f.band_completeness, 1e3 * r.f.band_accuracy_m, r.f.band_vertices,
                100 * r.f.near_completeness, 1e3 * r.f.near_accuracy_m, 1e3 * r.f.near_chamfer_m);
  std::printf("\n");
  for (const auto& n : notes) std::printf("- %s\n", n.c_str());
  if (!extra.empty()) {
    std::printf("- extra parameters:");
    for (const auto& e : extra) std::printf(" %s", e.c_str());
    std::printf("\n");
  }
  return 0;
}
