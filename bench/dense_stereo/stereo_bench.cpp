// The far field of the enhanced-mapping map: sensor depth only, + sparse SFM points
// (the main job today), + dense stereo (dense_stereo -> the far-field fusion of
// vdb_fusion), per sequence in two stages:
//   1. one run of examples/enhanced_rgbd_mapping.yaml (in-process, the real plugins)
//      with two dense_stereo nodes added: `stereo` on camera.frame + trajectory.pose and
//      `stereo_gt` on gt.pose. Taps keep the frames, both pose streams, the stereo depth
//      maps, the SFM points and the main job's own `fuse` mesh.
//   2. the maps side by side, each fused from the same frames and poses by
//      vdb::MapFusion (the library behind vdb_fusion, with the main job's `fuse`
//      parameters bound from the loaded graph), in seq order as vdb_fusion's seq join
//      pairs them:
//        depth      frames at trajectory.pose
//        sparse     + trajectory.sfm_points (the main job's map; its own `fuse` mesh is
//                   measured too, the check that stage 2 fuses like the node)
//        dense      + sparse + stereo.depth
//        dense_only + stereo.depth (no sparse points)
//        gt_depth / gt_dense   the same at ground-truth poses with stereo_gt.depth: the
//                   stereo method without the trajectory's error
//      (--in-graph instead adds these maps as vdb_fusion nodes to the graph of stage 1.)
// --gt-only: stage 1 is camera, gt_pose, stereo_gt and a `fuse` at gt.pose, for the
// gt_* maps only (no colour front end: quick, for the stereo method alone).
//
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
// re-run after the graph on up to 12 of the pairs the `stereo` node formed (same images,
// poses and parameters, bound from the loaded graph).
//
//   bench_stereo [--graph FILE] [--only corridor|room|kitchen-50|kitchen-300] [--data DIR]
//                [--threads N] [--gt-only] [--in-graph] [--set node.param=value]...
// --graph: the main job's graph (default examples/enhanced_rgbd_mapping.yaml; its camera
// block must be the example's).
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
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/stereo/pair_refine.hpp"
#include "rgbdflow/stereo/plane_sweep.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/tsdf/map_fusion.hpp"
#include "point_grid.hpp"
#include "run_graph.hpp"

using namespace rgbdflow;
using rgbdflow::bench::PointGrid;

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

/// What stage 1 keeps of one run (shared payloads, no copies).
struct Stage1 {
  std::mutex m;
  std::map<std::uint64_t, std::shared_ptr<const RgbdFrame>> frames;
  std::map<std::uint64_t, std::shared_ptr<const PoseStamped>> pose;        ///< trajectory.pose
  std::map<std::uint64_t, std::shared_ptr<const PoseStamped>> final_pose;  ///< trajectory.final_pose
  std::map<std::uint64_t, std::shared_ptr<const Features>> features;       ///< sift.features (detected)
  bool stereo_features = false;  ///< the `stereo` node takes sift.features (refines with them)
  /// stereo.depth's pairs swept again at the final poses (stage 2, before the maps)
  std::map<std::uint64_t, std::shared_ptr<const StereoDepth>> stereo_final;
  std::map<std::uint64_t, std::shared_ptr<const StereoDepth>> stereo_final_gtrel;  ///< diagnostic
  std::map<std::uint64_t, std::shared_ptr<const StereoDepth>> stereo, stereo_gt;
  std::vector<std::shared_ptr<const PointCloud>> sfm_points;
  std::map<std::string, TriangleMesh> meshes;  ///< of the graph's vdb_fusion nodes
  vdb::TsdfOptions tsdf;                       ///< the `fuse` node's, bound from the graph
  vdb::MapFusionOptions fusion;                ///< the `fuse` node's, bound from the graph
  stereo::SweepOptions sweep;                  ///< the `stereo` (or `stereo_gt`) node's
  stereo::PairRefineOptions refine;            ///< the `stereo` node's
};

struct RunOut {
  bool ok = false;
  std::string error;
  double seconds = 0;
};

RunOut run_graph(const std::string& name, const std::string& yaml, const std::vector<std::string>& overrides,
                 Stage1& s, const std::vector<std::string>& mesh_nodes, int threads) {
  RunOut out;
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  lo.overrides = overrides;
  GraphDef graph;
  try {
    graph = load_graph_string(yaml, registry, lo, "bench_stereo");
    // the parameters as the nodes bind them (the type's bindings, as the runtime attaches them)
    auto bound = [&](const char* name) -> std::optional<Params> {
      const NodeDef* n = graph.find_node(name);
      if (!n) return std::nullopt;
      Params p = n->params;
      p.attach(registry.find(n->type)->spec.bindings());
      return p;
    };
    if (const auto p = bound("fuse")) {
      s.tsdf = p->bind<vdb::TsdfOptions>();
      s.fusion = p->bind<vdb::MapFusionOptions>();
    }
    if (const auto p = bound("stereo")) {
      s.sweep = p->bind<stereo::SweepOptions>();
      s.refine = p->bind<stereo::PairRefineOptions>();
      for (const EdgeDef& e : graph.edges)
        if (e.to_node == "stereo" && e.to_port == "features") s.stereo_features = true;
    } else if (const auto g = bound("stereo_gt"))
      s.sweep = g->bind<stereo::SweepOptions>();
  } catch (const std::exception& e) {
    out.error = e.what();
    return out;
  }
  ExecutorOptions eo;
  eo.threads = threads;
  eo.output_dir = (std::filesystem::temp_directory_path() / ("rgbdflow_bench_stereo_" + name)).string();
  std::filesystem::create_directories(eo.output_dir);
  eo.enable_extensions = false;
  auto tap = [&](const std::string& port, std::function<void(const Packet&)> f) {
    if (graph.find_node(port.substr(0, port.find('.')))) eo.taps.push_back({port, std::move(f)});
  };
  tap("camera.frame", [&s](const Packet& p) {
    std::lock_guard<std::mutex> l(s.m);
    s.frames[p.header().seq] = p.as<RgbdFrame>();
  });
  tap("trajectory.pose", [&s](const Packet& p) {
    std::lock_guard<std::mutex> l(s.m);
    s.pose[p.header().seq] = p.as<PoseStamped>();
  });
  tap("sift.features", [&s](const Packet& p) {
    auto f = p.as<Features>();
    if (!f->detected) return;
    std::lock_guard<std::mutex> l(s.m);
    s.features[p.header().seq] = std::move(f);
  });
  tap("trajectory.final_pose", [&s](const Packet& p) {
    std::lock_guard<std::mutex> l(s.m);
    s.final_pose[p.header().seq] = p.as<PoseStamped>();
  });
  tap("trajectory.sfm_points", [&s](const Packet& p) {
    std::lock_guard<std::mutex> l(s.m);
    s.sfm_points.push_back(p.as<PointCloud>());
  });
  tap("stereo.depth", [&s](const Packet& p) {
    std::lock_guard<std::mutex> l(s.m);
    s.stereo[p.header().seq] = p.as<StereoDepth>();
  });
  tap("stereo_gt.depth", [&s](const Packet& p) {
    std::lock_guard<std::mutex> l(s.m);
    s.stereo_gt[p.header().seq] = p.as<StereoDepth>();
  });
  for (const auto& n : mesh_nodes)
    tap(n + ".mesh", [&s, n](const Packet& p) {
      std::lock_guard<std::mutex> l(s.m);
      s.meshes[n] = *p.as<TriangleMesh>();
    });
  const bench::GraphRun run = bench::run_graph(graph, registry, std::move(eo));
  out.ok = run.ok;
  out.error = run.error;
  out.seconds = run.seconds;
  return out;
}

/// The maps of the benchmark (stage 2, or vdb_fusion nodes with --in-graph).
struct MapConfig {
  const char* node;   ///< vdb_fusion node name (--in-graph; "fuse" is the main job's)
  const char* label;  ///< row label
  bool gt_poses, points;
  const char* stereo;                  ///< "", "stereo", "stereo_final" or "stereo_gt"
  float stereo_max_voxel_weight = -1;  ///< >= 0: instead of the `fuse` node's (stage 2 only)
  /// Poses of the main job: kStreaming (trajectory.pose), kReintegrated (fused at
  /// trajectory.pose, then re-integrated at trajectory.final_pose as `fuse` does, stereo
  /// moved by its keyframe's correction), kFinal (fused at trajectory.final_pose, the
  /// stereo of stereo_final after the sensor's frames and the points).
  enum Poses { kStreaming, kReintegrated, kFinal } poses = kStreaming;
};
const MapConfig kMaps[] = {
    {"fuse_depth", "sensor depth only", false, false, ""},
    {"fuse_sparse", "+ sparse SFM points (main job)", false, true, ""},
    {"fuse_dense", "+ sparse + dense stereo", false, true, "stereo"},
    {"fuse_dense_only", "sensor + dense stereo (no sparse)", false, false, "stereo"},
    {"fuse_dense_free", "+ sparse + dense stereo on voxels the sensor never saw", false, true, "stereo",
     0.0f},
    {"fuse_reint_sparse", "final poses (re-integrated): + sparse SFM points", false, true, "", -1,
     MapConfig::kReintegrated},
    {"fuse_reint_dense", "final poses (re-integrated): + sparse + dense stereo moved", false, true, "stereo",
     -1, MapConfig::kReintegrated},
    {"fuse_final_dense", "final poses: + sparse + dense stereo swept at the final poses", false, true,
     "stereo_final", -1, MapConfig::kFinal},
    {"fuse_final_dense_only", "final poses: sensor + dense stereo swept at the final poses", false, false,
     "stereo_final", -1, MapConfig::kFinal},
    {"fuse_final_gtrel", "final poses: sensor + dense stereo, each pair's relative pose from GT (diagnostic)",
     false, false, "stereo_final_gtrel", -1, MapConfig::kFinal},
    {"fuse_gt_depth", "GT poses: sensor depth only", true, false, ""},
    {"fuse_gt_dense", "GT poses: sensor + dense stereo", true, false, "stereo_gt"},
};

/// Whether --in-graph can run the map as a vdb_fusion node of the stage-1 graph.
bool in_graph_map(const MapConfig& c) {
  return c.stereo_max_voxel_weight < 0 && c.poses == MapConfig::kStreaming;
}

/// Stage 2: one map fused by vdb::MapFusion from what stage 1 kept.
TriangleMesh fuse_offline(const Stage1& s, const MapConfig& c, std::int64_t* stereo_maps, double* cpu_s) {
  const std::clock_t c0 = std::clock();
  vdb::MapFusionOptions fo = s.fusion;
  if (c.stereo_max_voxel_weight >= 0) fo.stereo_max_voxel_weight = c.stereo_max_voxel_weight;
  fo.pose_source = c.gt_poses ? vdb::PoseSource::kGroundTruth : vdb::PoseSource::kInput;
  fo.update_every = 0;  // no MapUpdates (they do not change the map)
  fo.reintegrate = c.poses == MapConfig::kReintegrated ? vdb::Reintegrate::kFinal : vdb::Reintegrate::kOff;
  vdb::MapFusion fusion(s.tsdf, fo);
  const std::string which = c.stereo;
  const auto& st = which == "stereo"               ? s.stereo
                   : which == "stereo_final"       ? s.stereo_final
                   : which == "stereo_final_gtrel" ? s.stereo_final_gtrel
                                                   : s.stereo_gt;
  const bool final_poses = c.poses == MapConfig::kFinal;
  const auto& poses = final_poses ? s.final_pose : s.pose;
  std::uint64_t last = 0;
  for (const auto& [seq, frame] : s.frames) {
    vdb::FusionStep step;
    step.seq = last = seq;
    step.frame = frame.get();
    if (const auto p = poses.find(seq); p != poses.end()) step.pose = p->second.get();
    if (!which.empty() && !final_poses)
      if (const auto d = st.find(seq); d != st.end()) step.stereo = d->second.get();
    fusion.step(step);
  }
  if (c.points)
    for (const auto& pc : s.sfm_points) {
      vdb::FusionStep step;
      step.seq = ++last;
      step.points = pc.get();
      fusion.step(step);
    }
  if (final_poses)  // swept at the end of stream: after the sensor's frames, as a re-integration fuses it
    for (const auto& [seq, d] : st) {
      vdb::FusionStep step;
      step.seq = seq;
      step.stereo = d.get();
      fusion.step(step);
    }
  if (c.poses == MapConfig::kReintegrated)
    for (const auto& [seq, p] : s.final_pose) {
      vdb::FusionStep step;
      step.seq = seq;
      step.final_pose = p.get();
      fusion.step(step);
    }
  const vdb::FinishResult r = fusion.finish(0.0);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "  %s: %s\n", c.node, w.c_str());
  *stereo_maps = fusion.volume().stats().far_field_integrated;
  *cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return *r.mesh;
}

/// The `stereo` node's features of keyframe `seq` handed to `refiner` (when it takes sift.features).
void give_features(const Stage1& s, stereo::PairRefiner& refiner, std::uint64_t seq) {
  if (!s.stereo_features || !refiner.options().enabled || refiner.has_features(seq)) return;
  if (const auto f = s.features.find(seq); f != s.features.end())
    refiner.add_features(seq, f->second->keypoints, f->second->descriptors, f->second->camera);
}

/// stereo.depth's pairs swept again with both keyframes at their final poses (what a
/// dense_stereo on trajectory.final_pose would give at end of stream), refined as the node
/// refines. gt_relative: the partner placed by the ground truth's relative pose from the keyframe's
/// final pose (a diagnostic: the pair's own pose error removed, the placement kept).
std::map<std::uint64_t, std::shared_ptr<const StereoDepth>> sweep_at_final(const Stage1& s,
                                                                           bool gt_relative) {
  std::map<std::uint64_t, std::shared_ptr<const StereoDepth>> out;
  stereo::PairRefineOptions ro = s.refine;
  ro.enabled = ro.enabled && !gt_relative;  // the true relative pose: nothing to refine
  stereo::PairRefiner refiner(ro);
  for (const auto& [seq, d] : s.stereo) {
    const auto fr = s.frames.find(d->ref_seq), fs = s.frames.find(d->src_seq);
    const auto pr = s.final_pose.find(d->ref_seq), ps = s.final_pose.find(d->src_seq);
    if (fr == s.frames.end() || fs == s.frames.end() || pr == s.final_pose.end() ||
        ps == s.final_pose.end() || !pr->second->valid || !ps->second->valid)
      continue;
    const RgbdFrame& a = *fr->second;
    const RgbdFrame& b = *fs->second;
    const Eigen::Isometry3d Ta = pr->second->T_world_camera * a.T_color_depth.inverse();
    Eigen::Isometry3d Tb = ps->second->T_world_camera * b.T_color_depth.inverse();
    if (gt_relative) {
      if (!a.T_world_camera_gt || !b.T_world_camera_gt) continue;
      Tb = pr->second->T_world_camera * a.T_world_camera_gt->inverse() * *b.T_world_camera_gt *
           b.T_color_depth.inverse();
    }
    const stereo::View ra{a.color, a.color_camera, Ta, a.depth, a.depth_camera, a.T_color_depth};
    const stereo::View sb{b.color, b.color_camera, Tb, b.depth, b.depth_camera, b.T_color_depth};
    give_features(s, refiner, d->ref_seq);
    give_features(s, refiner, d->src_seq);
    const stereo::PairOutcome o = stereo::refine_and_sweep(refiner, s.sweep, d->ref_seq, ra, d->src_seq, sb);
    if (!o.sweep.ok) continue;
    const stereo::SweepResult& r = o.sweep;
    const stereo::PairRefineResult& p = o.refine;
    if (std::getenv("BENCH_STEREO_PAIRS") && a.T_world_camera_gt && b.T_world_camera_gt && !gt_relative) {
      // the pair's relative rotation against the truth, as given and as refined [deg]
      const Eigen::Isometry3d gt_rel = (*b.T_world_camera_gt * b.T_color_depth.inverse()).inverse() *
                                       (*a.T_world_camera_gt * a.T_color_depth.inverse());
      auto err = [&](const Eigen::Isometry3d& Tsrc) {
        const Eigen::Isometry3d rel = Tsrc.inverse() * Ta;
        return Eigen::AngleAxisd(rel.linear() * gt_rel.linear().transpose()).angle() * 180.0 / M_PI;
      };
      std::fprintf(
          stderr,
          "final pair %llu-%llu: refined %d turned %.3f: error vs GT given %.3f refined %.3f med %.3f %.3f "
          "inl %d cand %d\n",
          static_cast<unsigned long long>(d->ref_seq), static_cast<unsigned long long>(d->src_seq), p.refined,
          p.rotation_change_deg, err(Tb), err(p.refined ? p.T_world_src : Tb), p.given_median_px,
          p.refined_median_px, p.inliers, p.candidates);
    }
    out[seq] = std::make_shared<StereoDepth>(
        StereoDepth{r.depth, r.sigma_m, r.confidence, r.color, r.camera, Ta, d->ref_seq, d->src_seq,
                    r.baseline_m, p.refined, p.inliers, p.rotation_change_deg, p.direction_change_deg});
  }
  return out;
}

/// Extra nodes appended to the main job (the `nodes:` map is the last block of the file).
std::string stereo_nodes(bool main_job, bool has_stereo = false) {
  std::string y =
      "\n  stereo_gt:\n    type: dense_stereo\n"
      "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: gt.pose }\n"
      "    params: { refine: false }\n";  // the true poses: nothing to refine
  if (main_job && !has_stereo)
    y += "  stereo:\n    type: dense_stereo\n"
         "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: trajectory.pose }\n";
  return y;
}

/// --in-graph: the maps as vdb_fusion nodes of the stage-1 graph.
std::string fusion_nodes() {
  std::string y;
  for (const MapConfig& c : kMaps) {
    if (!in_graph_map(c)) continue;  // stage 2 only
    y += "  " + std::string(c.node) + ":\n    type: vdb_fusion\n    inputs:\n" +
         "      frame: { from: camera.frame, queue: 40 }\n      pose: " +
         (c.gt_poses ? "gt.pose" : "trajectory.pose") + "\n";
    if (c.points) y += "      points: trajectory.sfm_points\n";
    if (c.stereo[0] != '\0') y += "      stereo: " + std::string(c.stereo) + ".depth\n";
    y += "    params: { voxel_m: 0.02, truncation_m: 0.08, vdb_file: \"\", mesh_file: \"\", preview_file: "
         "\"\" }\n";
  }
  return y;
}

/// Median thread CPU time per pair [ms]: the pair's refinement (when `refine`, one
/// PairRefiner over the pairs in seq order as the node keeps it) plus the sweep.
double thread_cpu_pairs_ms(const Stage1& s,
                           const std::map<std::uint64_t, std::shared_ptr<const StereoDepth>>& st,
                           const std::map<std::uint64_t, Eigen::Isometry3d>& poses, int n_max, int* n_timed,
                           double* max_ms, std::string* counts = nullptr, bool refine = false,
                           double* refine_ms = nullptr) {
  std::vector<double> ms, refine_cpu;
  stereo::PairRefiner refiner(s.refine);
  std::int64_t px = 0, valid = 0, sensor = 0, tex = 0, amb = 0, beyond = 0, lr = 0, unc = 0, planes = 0;
  for (const auto& [seq, d] : st) {
    if (static_cast<int>(ms.size()) >= n_max) break;
    const auto fr = s.frames.find(d->ref_seq), fs = s.frames.find(d->src_seq);
    const auto ps = poses.find(d->src_seq);
    if (fr == s.frames.end() || fs == s.frames.end() || ps == poses.end()) continue;
    const RgbdFrame& a = *fr->second;
    const RgbdFrame& b = *fs->second;
    const stereo::View ra{a.color, a.color_camera, d->T_world_camera,
                          a.depth, a.depth_camera, a.T_color_depth};
    stereo::View sb{b.color, b.color_camera, ps->second * b.T_color_depth.inverse(),
                    b.depth, b.depth_camera, b.T_color_depth};
    double refine_one = 0;
    if (refine) {
      give_features(s, refiner, d->ref_seq);
      give_features(s, refiner, d->src_seq);
      const stereo::PairRefineResult p = refiner.refine(d->ref_seq, ra, d->src_seq, sb);
      if (p.refined) sb.T_world_camera = p.T_world_src;
      refine_one = p.cpu_ms;
    }
    const stereo::SweepResult res = stereo::plane_sweep(ra, sb, s.sweep);
    if (!res.ok) continue;
    ms.push_back(res.cpu_ms + refine_one);
    refine_cpu.push_back(refine_one);
    px += res.pixels;
    valid += res.valid_pixels;
    sensor += res.sensor_covered;
    tex += res.low_texture;
    amb += res.ambiguous;
    beyond += res.beyond;
    lr += res.inconsistent;
    unc += res.uncertain;
    planes += res.planes;
  }
  if (counts && !ms.empty()) {
    char buf[400];
    const double n = std::max<double>(1.0, static_cast<double>(px)) / 100.0;
    std::snprintf(buf, sizeof buf,
                  "pixels: %.1f %% with depth, %.1f %% left to the sensor, %.1f %% low texture, %.1f %% "
                  "ambiguous, %.1f %% beyond max_depth_m, %.1f %% left-right inconsistent, %.1f %% too "
                  "uncertain; %.0f planes per sweep",
                  valid / n, sensor / n, tex / n, amb / n, beyond / n, lr / n, unc / n,
                  static_cast<double>(planes) / static_cast<double>(ms.size()));
    *counts = buf;
  }
  *n_timed = static_cast<int>(ms.size());
  if (ms.empty()) return -1;
  if (refine_ms) {
    std::sort(refine_cpu.begin(), refine_cpu.end());
    *refine_ms = refine_cpu[refine_cpu.size() / 2];
  }
  std::sort(ms.begin(), ms.end());
  *max_ms = ms.back();
  return ms[ms.size() / 2];
}

/// Per-pixel check of stereo depth maps against the exact synthetic depth of the same
/// camera (the fused far field only: true depth in (near_m, far_m]).
struct PixelFigures {
  std::int64_t maps = 0, far_truth = 0, valid = 0, within_1 = 0, within_3 = 0, gross = 0, gross_beyond = 0;
  std::vector<double> rel;
};

PixelFigures check_pixels(const std::map<std::uint64_t, std::shared_ptr<const StereoDepth>>& st,
                          synth::SceneKind kind, double near_m, double far_m) {
  PixelFigures f;
  synth::SequenceOptions so;
  so.kind = kind;
  const synth::Sequence seq(so);
  synth::Renderer r(synth::default_sensor(kind));
  for (const auto& [k, d] : st) {
    const cv::Mat truth = r.exact_depth(seq.static_scene(), d->camera, d->T_world_camera);
    ++f.maps;
    cv::Mat dump;
    const char* dump_dir = std::getenv("BENCH_STEREO_DUMP");
    if (dump_dir && f.maps % 5 == 0) dump = d->color.clone();
    for (int v = 0; v < truth.rows; ++v)
      for (int u = 0; u < truth.cols; ++u) {
        const double zt = truth.at<float>(v, u), z = d->depth.at<float>(v, u);
        const bool far_t = zt > near_m && zt <= far_m;
        f.far_truth += far_t;
        if (!(z > near_m && z <= far_m)) continue;
        ++f.valid;
        const double e = zt > 0 ? std::abs(z - zt) / zt : 1.0;
        f.rel.push_back(e);
        f.within_1 += e <= 0.01;
        f.within_3 += e <= 0.03;
        f.gross += e > 0.1;
        f.gross_beyond += e > 0.1 && !(zt > 0 && zt <= far_m);
        if (!dump.empty())
          dump.at<cv::Vec3b>(v, u) = e > 0.1    ? cv::Vec3b(0, 0, 255)
                                     : e > 0.03 ? cv::Vec3b(0, 255, 255)
                                                : cv::Vec3b(0, 255, 0);
      }
    if (!dump.empty()) cv::imwrite(std::string(dump_dir) + "/stereo_" + std::to_string(k) + ".png", dump);
  }
  std::sort(f.rel.begin(), f.rel.end());
  return f;
}

std::string pixel_note(const std::string& what, const PixelFigures& f) {
  char buf[512];
  const double n = std::max<double>(1.0, static_cast<double>(f.valid));
  std::snprintf(
      buf, sizeof buf,
      "%s: %lld maps; far-field pixels with a depth %.1f %% of those whose true depth is in the "
      "band; of them within 1 %% %.1f %%, within 3 %% %.1f %%, gross (> 10 %%) %.2f %% (truly beyond the "
      "band: %.2f %%), "
      "median error %.2f %%",
      what.c_str(), static_cast<long long>(f.maps),
      100.0 * static_cast<double>(f.valid) / std::max<double>(1.0, static_cast<double>(f.far_truth)),
      100.0 * static_cast<double>(f.within_1) / n, 100.0 * static_cast<double>(f.within_3) / n,
      100.0 * static_cast<double>(f.gross) / n, 100.0 * static_cast<double>(f.gross_beyond) / n,
      f.rel.empty() ? 0.0 : 100.0 * f.rel[f.rel.size() / 2]);
  return buf;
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

}  // namespace

int main(int argc, char** argv) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  std::string graph_file =
      std::string(src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT) + "/examples/enhanced_rgbd_mapping.yaml";
  std::string data =
      std::getenv("RGBDFLOW_TEST_DATA") ? std::getenv("RGBDFLOW_TEST_DATA") : "/work/shared/data";
  std::string only;
  int threads = 2;
  bool gt_only = false, in_graph = false, stereo_only = false;
  std::vector<std::string> extra;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--gt-only") {
      gt_only = true;
    } else if (a == "--stereo-only") {
      stereo_only = true;
    } else if (a == "--in-graph") {
      in_graph = true;
    } else if (has_value && a == "--data") {
      data = argv[++i];
    } else if (has_value && a == "--graph") {
      graph_file = argv[++i];
    } else if (has_value && a == "--only") {
      only = argv[++i];
    } else if (has_value && a == "--threads") {
      threads = std::atoi(argv[++i]);
    } else if (has_value && a == "--set") {
      extra.push_back(argv[++i]);
    } else {
      std::fprintf(
          stderr,
          "usage: bench_stereo [--graph FILE] [--only corridor|room|kitchen-50|kitchen-300] [--data DIR] "
          "[--threads N] [--gt-only] [--stereo-only] [--in-graph] [--set node.param=value]...\n(unknown or "
          "incomplete argument '%s')\n",
          a.c_str());
      return 2;
    }
  }
  const std::string yaml = read_file(graph_file);
  if (yaml.empty()) {
    std::fprintf(stderr, "cannot read the graph %s\n", graph_file.c_str());
    return 1;
  }
  const std::string cam_block =
      "    type: synthetic_rgbd\n    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }\n";
  if (yaml.find(cam_block) == std::string::npos) {
    std::fprintf(stderr, "%s: its camera block is not the example graph's; update the benchmark\n",
                 graph_file.c_str());
    return 1;
  }
  // kitchen: the main job as it is, the depth range at 2 m, and stereo planes to 5 m with
  // pairs within the short kitchen paths (>= 0.2 m apart).
  const std::vector<std::string> kitchen_stereo = {"min_baseline_m=0.2", "max_depth_m=5.0"};
  std::vector<std::string> kitchen = {"fuse.depth_max_m=2.0"};
  for (const char* node : {"stereo", "stereo_gt"}) {
    if (gt_only && std::string(node) == "stereo") continue;
    for (const auto& p : kitchen_stereo) kitchen.push_back(std::string(node) + "." + p);
  }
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
    std::string g;
    if (gt_only) {
      g = "graph: bench_stereo_gt\nnodes:\n  camera:\n" + c.camera +
          "  gt:\n    type: gt_pose\n    inputs: { frame: camera.frame }\n"
          "  fuse:\n    type: vdb_fusion\n"
          "    inputs: { frame: { from: camera.frame, queue: 40 }, pose: gt.pose }\n"
          "    params: { voxel_m: 0.02, truncation_m: 0.08, depth_max_m: " +
          std::to_string(c.depth_max_m) + ", vdb_file: \"\", mesh_file: \"\", preview_file: \"\" }\n" +
          stereo_nodes(false);
    } else {
      g = yaml;
      g.replace(g.find(cam_block), cam_block.size(), c.camera);
      g += stereo_nodes(true, g.find("\n  stereo:\n") != std::string::npos);
      if (in_graph) g += fusion_nodes();
    }
    std::vector<std::string> ov = c.overrides;
    if (in_graph && !gt_only)
      for (const MapConfig& m : kMaps)
        if (in_graph_map(m))
          ov.push_back(std::string(m.node) + ".depth_max_m=" + std::to_string(c.depth_max_m));
    ov.insert(ov.end(), extra.begin(), extra.end());
    std::fprintf(stderr, "running %s ...\n", c.name.c_str());
    Stage1 s;
    std::vector<std::string> mesh_nodes = {"fuse"};
    if (in_graph)
      for (const MapConfig& m : kMaps)
        if (in_graph_map(m)) mesh_nodes.push_back(m.node);
    const RunOut r = run_graph(c.name, g, ov, s, mesh_nodes, threads);
    if (!r.ok) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), r.error.c_str());
      notes.push_back(c.name + ": run failed: " + r.error);
      continue;
    }
    if (c.synthetic) {
      for (const char* n : {"stereo", "stereo_gt"}) {
        const auto& st = std::string(n) == "stereo" ? s.stereo : s.stereo_gt;
        if (!st.empty())
          notes.push_back(c.name + ", " + n + " vs exact depth: " +
                          pixel_note("depth maps", check_pixels(st, c.kind, s.tsdf.depth_max_m, kFar)));
      }
    }
    if (!s.stereo.empty()) {
      std::vector<double> rot, dir, inl;
      for (const auto& [k, d] : s.stereo)
        if (d->refined) {
          if (std::getenv("BENCH_STEREO_PAIRS"))
            std::fprintf(stderr, "pair %llu-%llu: %d inliers, turned %.3f deg, baseline %.3f deg\n",
                         static_cast<unsigned long long>(d->ref_seq),
                         static_cast<unsigned long long>(d->src_seq), d->refine_inliers,
                         d->refine_rotation_deg, d->refine_direction_deg);
          rot.push_back(d->refine_rotation_deg);
          dir.push_back(d->refine_direction_deg);
          inl.push_back(d->refine_inliers);
        }
      auto med = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v.empty() ? 0.0 : v[v.size() / 2];
      };
      char buf[400];
      std::snprintf(
          buf, sizeof buf,
          "%s, stereo: %zu of %zu pairs refined from their SIFT matches (median %.0f inliers; the "
          "refinement turned the relative rotation by %.3f deg and the baseline by %.2f deg, medians)",
          c.name.c_str(), rot.size(), s.stereo.size(), med(inl), med(rot), med(dir));
      notes.push_back(buf);
    }
    if (stereo_only) {
      int timed = 0;
      double max_ms = 0;
      std::map<std::uint64_t, Eigen::Isometry3d> poses;
      for (const auto& [seq, f] : s.frames)
        if (f->T_world_camera_gt) poses[seq] = *f->T_world_camera_gt;
      cv::setNumThreads(1);
      std::string counts;
      const double ms = thread_cpu_pairs_ms(s, s.stereo_gt, poses, 6, &timed, &max_ms, &counts);
      char buf[640];
      std::snprintf(buf, sizeof buf, "%s: plane_sweep %.1f ms CPU per pair over %d pairs (one core); %s",
                    c.name.c_str(), ms, timed, counts.c_str());
      notes.push_back(buf);
      continue;
    }
    // truth
    Truth truth;
    std::vector<Eigen::Isometry3d> gt;
    for (const auto& [seq, f] : s.frames)
      if (f->T_world_camera_gt) gt.push_back(*f->T_world_camera_gt);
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
          "    params: { pose_source: ground_truth, voxel_m: 0.02, truncation_m: 0.08, depth_max_m: 8.0, "
          "vdb_file: \"\", mesh_file: \"\", preview_file: \"\" }\n";
      Stage1 rt;
      const RunOut rr = run_graph(c.name + "_reference", ref_yaml, {}, rt, {"ref"}, threads);
      if (!rr.ok) {
        notes.push_back(c.name + ": reference failed: " + rr.error);
        continue;
      }
      for (const auto& v : rt.meshes["ref"].vertices) ref_pts.push_back(v.cast<double>());
      // near: seen unoccluded within the depth range by some frame (quarter-res depth)
      truth.band.assign(ref_pts.size(), 1);
      for (const auto& [seq, f] : s.frames) {
        if (!f->T_world_camera_gt) continue;
        const Eigen::Isometry3d T_cw = f->T_world_camera_gt->inverse();
        const cv::Mat& d = f->depth;
        const PinholeCamera& q = f->depth_camera;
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
    if (!gt_only && !in_graph) {
      s.stereo_final = sweep_at_final(s, false);
      if (c.synthetic) s.stereo_final_gtrel = sweep_at_final(s, true);
      notes.push_back(c.name + ": " + std::to_string(s.final_pose.size()) + " final poses; " +
                      std::to_string(s.stereo_final.size()) + " of " + std::to_string(s.stereo.size()) +
                      " stereo pairs swept again at them");
      if (c.synthetic && !s.stereo_final.empty())
        notes.push_back(
            c.name + ", stereo at the final poses vs exact depth: " +
            pixel_note("depth maps", check_pixels(s.stereo_final, c.kind, s.tsdf.depth_max_m, kFar)));
      if (c.synthetic && !s.stereo_final_gtrel.empty())
        notes.push_back(
            c.name + ", stereo at the final poses with each pair's relative pose from GT vs exact depth: " +
            pixel_note("depth maps", check_pixels(s.stereo_final_gtrel, c.kind, s.tsdf.depth_max_m, kFar)));
    }
    // timing: plane_sweep on one OpenCV thread, the pairs of `stereo` (or `stereo_gt`)
    std::map<std::uint64_t, Eigen::Isometry3d> poses;
    for (const auto& [seq, p] : s.pose)
      if (p->valid) poses[seq] = p->T_world_camera;
    if (gt_only)
      for (const auto& [seq, f] : s.frames)
        if (f->T_world_camera_gt) poses[seq] = *f->T_world_camera_gt;
    const int cv_threads = cv::getNumThreads();
    cv::setNumThreads(1);
    int timed = 0;
    double max_ms = 0;
    std::string counts;
    double refine_ms = 0;
    const bool refine = !gt_only && s.refine.enabled;
    const double ms = thread_cpu_pairs_ms(s, gt_only ? s.stereo_gt : s.stereo, poses, 12, &timed, &max_ms,
                                          &counts, refine, &refine_ms);
    cv::setNumThreads(cv_threads);
    char buf[1200];
    std::snprintf(
        buf, sizeof buf,
        "%s: %zu frames, %zu stereo pairs on the main job's poses, %zu on GT poses; truth %zu samples "
        "(%zu in the band); stage 1 %.0f s wall; time per pair %.1f ms thread CPU (median, max %.1f; "
        "refinement %.1f ms of it, median) over %d pairs (one core); %s",
        c.name.c_str(), s.frames.size(), s.stereo.size(), s.stereo_gt.size(), truth.samples.size(), nb,
        r.seconds, ms, max_ms, refine_ms, timed, counts.c_str());
    notes.push_back(buf);
    if (const auto it = s.meshes.find("fuse"); it != s.meshes.end())
      rows.push_back({c.name, gt_only ? "graph `fuse` at GT poses (check)" : "the main job's `fuse` (graph)",
                      measure(it->second, truth)});
    for (const MapConfig& m : kMaps) {
      if (gt_only && !m.gt_poses) continue;
      if (in_graph) {
        const auto it = s.meshes.find(m.node);
        if (it != s.meshes.end()) rows.push_back({c.name, m.label, measure(it->second, truth)});
        continue;
      }
      if (std::string(m.stereo) == "stereo_final_gtrel" && s.stereo_final_gtrel.empty()) continue;
      std::int64_t maps = 0;
      double cpu = 0;
      const TriangleMesh mesh = fuse_offline(s, m, &maps, &cpu);
      rows.push_back({c.name, m.label, measure(mesh, truth)});
      if (m.stereo[0] != '\0') {
        std::snprintf(buf, sizeof buf, "%s, %s: %lld stereo depth maps fused, fusion %.1f s CPU",
                      c.name.c_str(), m.label, static_cast<long long>(maps), cpu);
        notes.push_back(buf);
      }
    }
  }
  std::printf("\n# Far field: sensor depth, sparse SFM points, dense stereo (bench_stereo)\n\n");
  std::printf(
      "| sequence | map | band completeness (<= 2 voxels) | band accuracy mm | band vertices | in range: "
      "completeness | in range: accuracy mm | in range: Chamfer mm |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) {
    char accuracy[32] = "-";  // no mesh vertex in the band: no accuracy
    if (r.f.band_vertices) std::snprintf(accuracy, sizeof accuracy, "%.1f", 1e3 * r.f.band_accuracy_m);
    std::printf("| %s | %s | %.1f %% | %s | %zu | %.1f %% | %.2f | %.2f |\n", r.seq.c_str(), r.config.c_str(),
                100 * r.f.band_completeness, accuracy, r.f.band_vertices, 100 * r.f.near_completeness,
                1e3 * r.f.near_accuracy_m, 1e3 * r.f.near_chamfer_m);
  }
  std::printf("\n");
  for (const auto& n : notes) std::printf("- %s\n", n.c_str());
  if (!extra.empty()) {
    std::printf("- extra parameters:");
    for (const auto& e : extra) std::printf(" %s", e.c_str());
    std::printf("\n");
  }
  return 0;
}
