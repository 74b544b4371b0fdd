// Accuracy of the whole enhanced-mapping pipeline against ground truth: runs the example
// graphs in-process (loader + executor, the real plugins) on the synthetic corridor and
// room and on ../shared/data/kitchen-50 and kitchen-300, taps their ports, and prints per
// sequence:
//   scale error      |s_pauta - s_true| / s_true, s_true = similarity (Umeyama/Horn)
//                    between the SFM keyframe centres and the true colour-camera centres
//                    of the registered SFM chain (target < 0.5 %)
//   registration     final per-axis mean |error| of Besl's last iteration (Table 2; < 1 cm)
//   ATE RMSE         absolute trajectory (eq. 11; streaming, and `final_pose`: every frame with
//                    the final registrations) vs ground truth, rigid Horn alignment
//                    (TUM evaluate_ate definition; corridor target < 2 cm); the depth-only
//                    (ICP) trajectory's ATE side by side
//   loops            closures the loop_closure node found, loop edges in the final pose
//                    graph, candidates refused, its CPU per keyframe (when the graph has one)
//   map              the TSDF mesh of `fuse` (re-integrated at the final poses with
//                    reintegrate: final) and, in the same run, of two copies of `fuse` with
//                    its parameters: reintegrate off (the streaming map) and pose_source
//                    ground_truth, frames only (the reference): Chamfer distance to the
//                    reference mesh (mean of both directions, each vertex's nearest vertex
//                    within 20 cm; the shares beyond 20 cm apart), and on the synthetic
//                    scenes the mean distance of the mesh to the exact surfaces (capped at
//                    20 cm); the re-integration's time and memory per frame
//
// The synthetic scenes run examples/enhanced_rgbd_mapping.yaml with its camera's scene
// swapped; the recordings (kitchen-50, kitchen-300) run examples/enhanced_rgbd_mapping_tum.yaml
// with RGBDFLOW_TUM set to their folder, as a user runs their own recording (`--graph-tum
// swap`: the synthetic graph with its camera swapped for tum_rgbd, depth cut at 3 m).
//
//   bench_mapping_accuracy [--graph examples/enhanced_rgbd_mapping.yaml]
//                          [--graph-tum examples/enhanced_rgbd_mapping_tum.yaml] [--data DIR]
//                          [--only corridor|room|kitchen-50|kitchen-300] [--threads N] [--peer off]
//                          [--set node.param=value]... [--maps off] [--starts 0,2,4,10] [--reversed]
// --starts: each recording again from those first frames (rows "kitchen-300@4"), and a line
// per recording with the mean and worst ATE over them and how often the streaming and
// the final trajectory are not worse than depth tracking alone.
// --reversed: each recording also played backwards (rows "kitchen-300-reversed", with
// --starts its own starts): a copy of its folder in $TMPDIR whose frame lists run from the
// last frame to the first, stamps t_last - t, the image folders linked, not copied. The
// camera then travels the other way through the same scene: a second path from the same
// frames, for parameters that would fit one direction only.
// Each sequence also leaves per_frame.csv (unaligned per-frame errors of the streaming
// poses, keyframe flags, the source of each pose) in $TMPDIR/rgbdflow_accuracy_<sequence>/.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/resource.h>

#include <yaml-cpp/yaml.h>

#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/graph/executor.hpp"
#include "rgbdflow/graph/loader.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "point_grid.hpp"
#include "run_graph.hpp"
#ifdef RGBDFLOW_HAVE_SYNTH
#include "rgbdflow/synthetic/scene.hpp"
#endif
#ifdef RGBDFLOW_HAVE_OPEN3D
#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/pipelines/odometry/Odometry.h>
#endif

using namespace rgbdflow;

namespace {

struct Taps {
  std::mutex m;
  std::map<std::uint64_t, std::pair<double, Eigen::Isometry3d>> gt;  // seq -> (stamp, T_world_depth)
  Eigen::Isometry3d T_color_depth = Eigen::Isometry3d::Identity();
  std::map<std::uint64_t, TiePoints> ties;  // header seq -> tie points (no points kept)
  std::map<std::uint64_t, Registration> regs;
  std::map<std::uint64_t, ScaleEstimate> scales;
  std::vector<eval::TimedPose> est, icp, final_est;
  std::map<std::uint64_t, std::string> final_source;  // seq -> "graph:k" / "graph:k-k'" / "sfm:..."
  std::map<std::uint64_t, std::pair<Eigen::Isometry3d, std::string>> est_by_seq;  // seq -> (pose, source)
  std::map<std::uint64_t, Eigen::Isometry3d> icp_by_seq;
  int fallback_frame = 0, fallback_velocity = 0;
  std::string trajectory_json, trajectory_summary;  // trajectory.report
  std::string loops_json, loops_summary;            // the loop_closure node's report, when there is one
  std::vector<RelativePose> loops;                  // the closures it found
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes;  // fuse node -> its mesh
  std::shared_ptr<const TsdfMap> map;                                 // fuse.map at the end
};

/// The map figures of one fusion node's mesh [m]; -1: not measured.
struct MapFigures {
  double chamfer = -1, to_ref = -1, from_ref = -1, to_truth = -1;
  double off_ref = 0,
         missed = 0;  ///< shares: vertices with no reference vertex within kMapCap, and the reverse
  std::size_t vertices = 0;
};

struct Figures {
  std::string name;
  bool ran = false;
  std::string error;
  double scale = 0, scale_true = 0, scale_err = -1;
  Eigen::Vector3d reg_err = Eigen::Vector3d::Constant(-1);
  int reg_points = 0;
  double ate = -1, ate_icp = -1, ate_final = -1;
  int frames = 0, keyframes = 0, chains = 0;
  // Tie points against the exact synthetic surfaces (mean distance [m]; -1: not measured):
  // the depth partner (true ref pose) and the SFM point (its pair's ref keyframe, true
  // pose and true scale), i.e. depth lookup vs triangulation.
  double tie_depth_err = -1, tie_sfm_err = -1;
  // SFM points along their ref ray against the ray-cast true range (true pose and scale):
  // mean |range error| [m], the per-pair median range ratio's spread (|median - 1|, mean
  // over pairs: scale error of each pair in the chain), and the mean |range error| once
  // each pair's median ratio is divided out (the per-point triangulation noise).
  double ray_err = -1, pair_scale_dev = -1, ray_err_pair_scaled = -1;
  // The same range errors by the pair's ray intersection angle (< 3, 3-6, 6-12, >= 12 deg).
  long bin_n[4] = {0, 0, 0, 0};
  double bin_abs[4] = {0, 0, 0, 0}, bin_signed[4] = {0, 0, 0, 0};
  /// Per SFM chain with a valid registration: its last accepted scale against the chain's
  /// own true scales. A monocular chain's scale drifts; then no single scale fits it, and
  /// scale_err (one similarity over the chain) depends on which chain and how far it went.
  struct ChainScale {
    std::string chain;
    double scale = 0;          ///< the last valid registration's
    double scale_true = 0;     ///< similarity of its keyframe centres to the true ones
    double half_true[2] = {};  ///< the same over the first and the second half of its keyframes
    int pairs = 0;             ///< consecutive keyframe pairs with ground truth at both ends
    /// |scale * SFM baseline / true baseline - 1| over those pairs: median, 90 %
    double pair_median = -1, pair_p90 = -1;
  };
  std::vector<ChainScale> chain_scales;
  double seconds = 0;
  int colour_frames = -1;  ///< streaming poses placed with a colour-derived (SFM) scale
  int colour_final = -1;   ///< final poses at or between pose-graph keyframes with a colour edge
  int fallback_frame = 0, fallback_velocity = 0;  ///< depth tracking fallbacks (icp.pose status)
  /// The final pose graph's colour edges (used / refused by the depth consistency gate,
  /// chains refused) and the streaming poses the lag bound released (trajectory.report).
  int edges_used = -1, edges_refused = -1, chains_refused = -1, lag_releases = -1;
  std::string trajectory_summary;
  /// Loop closures: found by the loop_closure node, loop edges in the final pose graph,
  /// candidates refused, CPU per keyframe (-1: no loop_closure node in the graph).
  int loops_found = -1, loop_edges = -1, loops_refused = -1;
  double loop_cpu_ms = -1;
  std::string loops_summary;
  double loop_err_mm_max = 0, loop_err_deg_max = 0;  ///< of the closures against the ground truth
  std::string loop_errors;                           ///< each closure's error against the ground truth
  double ate_o3d = -1;  ///< Open3D hybrid RGB-D odometry, frame to frame, same frames
  int o3d_failures = 0;
  double o3d_cpu_s = 0;
  std::string params;  ///< the per-sequence overrides, printed under the table
  bool maps = false;   ///< the map figures below were measured
  MapFigures map_streaming, map_final, map_gt;
  std::int64_t reintegrated = 0, store_bytes = 0, fused = 0;
  double reintegrate_ms = 0, store_ms = 0;
};

constexpr double kMapCap = 0.2;  ///< nearest-vertex distances are capped here [m]

/// Of each of `a`'s points the distance to its nearest point of `b`: the mean over those
/// within kMapCap, and the share of `a` farther than that (*beyond).
double mean_nearest(const std::vector<Eigen::Vector3d>& a, const bench::PointGrid& b, double* beyond) {
  double sum = 0;
  std::size_t n = 0;
  for (const auto& p : a) {
    double d = 0;
    if (b.nearest(p, kMapCap, &d) < 0) continue;
    sum += d;
    ++n;
  }
  *beyond = a.empty() ? 0 : 1.0 - static_cast<double>(n) / static_cast<double>(a.size());
  return n ? sum / static_cast<double>(n) : -1;
}

std::vector<Eigen::Vector3d> vertices_of(const TriangleMesh& m) {
  std::vector<Eigen::Vector3d> v;
  v.reserve(m.vertices.size());
  for (const auto& p : m.vertices) v.push_back(p.cast<double>());
  return v;
}

// The streaming map and the reference in the same run: copies of `fuse` with its
// parameters and inputs, `fuse_streaming` without re-integration and `fuse_gt` at the
// frames' ground truth (frames only), neither writing files. False when the graph has no
// `fuse` that re-integrates. The far-field stereo (`fuse.stereo`) is taken out of `fuse`
// (and its producer, when nothing else takes its output): the reference has the sensor's
// range only, and bench_stereo measures the far field against the exact surfaces.
bool add_map_variants(GraphDef& g) {
  const NodeDef* fuse = g.find_node("fuse");
  if (!fuse || !fuse->params.has("reintegrate") || fuse->params.get<std::string>("reintegrate") != "final")
    return false;
  std::vector<std::string> stereo_producers;
  for (const EdgeDef& e : g.edges)
    if (e.to_node == "fuse" && e.to_port == "stereo") stereo_producers.push_back(e.from_node);
  std::erase_if(g.edges, [](const EdgeDef& e) { return e.to_node == "fuse" && e.to_port == "stereo"; });
  for (const std::string& p : stereo_producers) {
    if (std::any_of(g.edges.begin(), g.edges.end(), [&](const EdgeDef& e) { return e.from_node == p; }))
      continue;
    std::erase_if(g.edges, [&](const EdgeDef& e) { return e.to_node == p; });
    std::erase_if(g.nodes, [&](const NodeDef& n) { return n.name == p; });
  }
  fuse = g.find_node("fuse");
  std::vector<EdgeDef> edges;
  for (const auto& [name, gt] : {std::pair<const char*, bool>{"fuse_streaming", false}, {"fuse_gt", true}}) {
    NodeDef n = *fuse;
    n.name = name;
    n.params.set("reintegrate", std::string("off"));
    if (gt) n.params.set("pose_source", std::string("ground_truth"));
    for (const char* f : {"vdb_file", "mesh_file", "preview_file"}) n.params.set(f, std::string());
    g.nodes.push_back(n);
    for (const EdgeDef& e : g.edges) {
      if (e.to_node != "fuse" || e.to_port == "final_pose" || (gt && e.to_port != "frame")) continue;
      EdgeDef c = e;
      c.to_node = name;
      edges.push_back(c);
    }
  }
  g.edges.insert(g.edges.end(), edges.begin(), edges.end());
  return true;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A TUM-layout folder played backwards, in `out`: rgb.txt, depth.txt and (when present)
// groundtruth.txt with their rows in reverse order and each stamp t replaced by
// t_last - t (t_last the largest stamp of the three lists, so the association between
// them is unchanged); every other entry of `folder` (the image folders, camera.yaml)
// linked. Returns "" or what went wrong, naming the file.
std::string write_reversed(const std::filesystem::path& folder, const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  const char* lists[] = {"rgb.txt", "depth.txt", "groundtruth.txt"};
  std::map<std::string, std::pair<std::vector<std::string>, std::vector<std::pair<double, std::string>>>>
      rows;
  double last = -1e300;
  for (const char* name : lists) {
    const fs::path file = folder / name;
    if (!fs::exists(file)) {
      if (std::string(name) == "groundtruth.txt") continue;
      return file.string() + ": not found";
    }
    std::ifstream in(file);
    auto& [comments, data] = rows[name];
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      if (line.empty()) continue;
      if (line[0] == '#') {
        comments.push_back(line);
        continue;
      }
      std::istringstream ls(line);
      double t = 0;
      std::string rest;
      if (!(ls >> t)) return file.string() + ":" + std::to_string(line_no) + ": expected a timestamp";
      std::getline(ls, rest);
      data.emplace_back(t, rest);
      last = std::max(last, t);
    }
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  fs::create_directories(out, ec);
  if (ec) return out.string() + ": " + ec.message();
  for (const auto& [name, content] : rows) {
    std::ofstream o(out / name);
    for (const auto& c : content.first) o << c << "\n";
    o << "# played backwards (bench_mapping_accuracy --reversed): rows reversed, stamp = "
      << std::to_string(last) << " - original stamp\n";
    for (auto it = content.second.rbegin(); it != content.second.rend(); ++it) {
      char stamp[64];
      std::snprintf(stamp, sizeof stamp, "%.6f", last - it->first);
      o << stamp << it->second << "\n";
    }
    if (!o) return (out / name).string() + ": cannot write";
  }
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (rows.count(name) != 0) continue;
    fs::create_symlink(fs::absolute(entry.path()), out / name, ec);
    if (ec) return (out / name).string() + ": " + ec.message();
  }
  return "";
}

#ifdef RGBDFLOW_HAVE_SYNTH
// Distance along the ray c + t d (d unit) to the nearest face seen from its front, or -1.
double ray_depth(const synth::Scene& scene, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  double best = -1;
  for (const auto& f : scene.faces) {
    const double den = f.normal.dot(d);
    if (den >= -1e-9) continue;  // back face or parallel
    const double t = f.normal.dot(f.center - c) / den;
    if (t <= 0 || (best > 0 && t >= best)) continue;
    const Eigen::Vector3d q = c + t * d - f.center;
    if (std::abs(q.dot(f.axis_u)) > f.half_u || std::abs(q.dot(f.axis_v)) > f.half_v) continue;
    best = t;
  }
  return best;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
#endif

// Per-frame diagnosis, unaligned (both trajectories start at the first frame's ground
// truth): position error of eq. 11 and of ICP, rotation error, keyframe flag, source.
void write_per_frame(const Taps& taps, const std::string& file) {
  std::set<std::uint64_t> keyframes;
  for (const auto& [seq, t] : taps.ties) {
    keyframes.insert(t.ref_seq);
    keyframes.insert(t.cur_seq);
  }
  std::ofstream f(file);
  f << "seq,keyframe,source,gt_x,gt_y,gt_z,err_x,err_y,err_z,err_mm,rot_err_deg,icp_err_x,icp_err_y,icp_err_"
       "z\n";
  for (const auto& [seq, sp] : taps.gt) {
    const auto e = taps.est_by_seq.find(seq);
    const auto i = taps.icp_by_seq.find(seq);
    if (e == taps.est_by_seq.end() || i == taps.icp_by_seq.end()) continue;
    const Eigen::Isometry3d& T = sp.second;
    const Eigen::Vector3d d = e->second.first.translation() - T.translation();
    const Eigen::Vector3d di = i->second.translation() - T.translation();
    const double rot =
        Eigen::AngleAxisd(T.linear().transpose() * e->second.first.linear()).angle() * 180 / M_PI;
    f << seq << ',' << keyframes.count(seq) << ',' << e->second.second << ',' << T.translation().x() << ','
      << T.translation().y() << ',' << T.translation().z() << ',' << d.x() << ',' << d.y() << ',' << d.z()
      << ',' << d.norm() * 1e3 << ',' << rot << ',' << di.x() << ',' << di.y() << ',' << di.z() << '\n';
  }
}

/// `source` names the graph in load errors (file:line:col): the file `yaml` was read from
/// (a swapped camera block keeps its line count).
Figures run(const std::string& name, const std::string& source, std::string yaml,
            const std::vector<std::string>& overrides, const std::string& out_dir, int threads, bool maps) {
  Figures fig;
  fig.name = name;
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  lo.overrides = overrides;
  Taps taps;
  GraphDef graph;
  try {
    graph = load_graph_string(yaml, registry, lo, source);
  } catch (const std::exception& e) {
    fig.error = e.what();
    return fig;
  }
  ExecutorOptions eo;
  eo.threads = threads;
  eo.output_dir = out_dir;
  eo.enable_extensions = false;
  fig.maps = maps && add_map_variants(graph);
  if (fig.maps) {
    for (const char* n : {"fuse", "fuse_streaming", "fuse_gt"})
      eo.taps.push_back({std::string(n) + ".mesh", [&taps, n](const Packet& p) {
                           std::lock_guard<std::mutex> l(taps.m);
                           taps.meshes[n] = p.as<TriangleMesh>();
                         }});
    eo.taps.push_back({"fuse.map", [&taps](const Packet& p) {
                         std::lock_guard<std::mutex> l(taps.m);
                         taps.map = p.as<TsdfMap>();
                       }});
  }
  eo.taps.push_back({"camera.frame", [&](const Packet& p) {
                       const auto f = p.as<RgbdFrame>();
                       if (!f || !f->T_world_camera_gt) return;
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.gt[p.header().seq] = {f->stamp_s, *f->T_world_camera_gt};
                       taps.T_color_depth = f->T_color_depth;
                     }});
  eo.taps.push_back({"tri.tie_points", [&](const Packet& p) {
                       const auto t = p.as<TiePoints>();
                       TiePoints light;
                       light.sfm_frame = t->sfm_frame;
                       light.ref_seq = t->ref_seq;
                       light.cur_seq = t->cur_seq;
                       light.T_sfm_cur = t->T_sfm_cur;
                       light.sfm = t->sfm;  // for the tie-point errors against the true surfaces
                       light.depth = t->depth;
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.ties[p.header().seq] = light;
                     }});
  eo.taps.push_back({"besl.registration", [&](const Packet& p) {
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.regs[p.header().seq] = *p.as<Registration>();
                     }});
  eo.taps.push_back({"pauta.scale", [&](const Packet& p) {
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.scales[p.header().seq] = *p.as<ScaleEstimate>();
                     }});
  eo.taps.push_back({"trajectory.pose", [&](const Packet& p) {
                       const auto q = p.as<PoseStamped>();
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.est.push_back({q->stamp_s, q->T_world_camera});
                       taps.est_by_seq[p.header().seq] = {q->T_world_camera, q->status};
                     }});
  eo.taps.push_back({"trajectory.final_pose", [&](const Packet& p) {
                       const auto q = p.as<PoseStamped>();
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.final_est.push_back({q->stamp_s, q->T_world_camera});
                       taps.final_source[p.header().seq] = q->status;
                     }});
  eo.taps.push_back({"trajectory.report", [&](const Packet& p) {
                       std::lock_guard<std::mutex> l(taps.m);
                       taps.trajectory_json = p.as<Report>()->json;
                       taps.trajectory_summary = p.as<Report>()->markdown;
                     }});
  for (const auto& n : graph.nodes)
    if (n.type == "loop_closure")
      eo.taps.push_back({n.name + ".report", [&](const Packet& p) {
                           std::lock_guard<std::mutex> l(taps.m);
                           taps.loops_json = p.as<Report>()->json;
                           taps.loops_summary = p.as<Report>()->markdown;
                         }});
  for (const auto& n : graph.nodes)
    if (n.type == "loop_closure")
      eo.taps.push_back({n.name + ".loop", [&](const Packet& p) {
                           if (!p.as<RelativePose>()->valid) return;
                           std::lock_guard<std::mutex> l(taps.m);
                           taps.loops.push_back(*p.as<RelativePose>());
                         }});
  eo.taps.push_back({"icp.pose", [&](const Packet& p) {
                       const auto q = p.as<PoseStamped>();
                       std::lock_guard<std::mutex> l(taps.m);
                       if (q->valid) taps.icp.push_back({q->stamp_s, q->T_world_camera});
                       if (q->status.find("fallback frame-to-frame") != std::string::npos)
                         ++taps.fallback_frame;
                       if (q->status.find("constant velocity") != std::string::npos) ++taps.fallback_velocity;
                       taps.icp_by_seq[p.header().seq] = q->T_world_camera;
                     }});
  const bench::GraphRun run = bench::run_graph(graph, registry, std::move(eo));
  fig.seconds = run.seconds;
  fig.error = run.error;
  if (!run.ok) return fig;
  fig.ran = true;
  fig.frames = static_cast<int>(taps.gt.size());
  fig.keyframes = static_cast<int>(taps.ties.size());
  std::vector<eval::TimedPose> gt;
  for (const auto& [seq, sp] : taps.gt) gt.push_back({sp.first, sp.second});
  if (const auto a = eval::evaluate_ate(gt, taps.est); a.ok) fig.ate = a.stats.rmse;
  if (const auto a = eval::evaluate_ate(gt, taps.icp); a.ok) fig.ate_icp = a.stats.rmse;
  if (const auto a = eval::evaluate_ate(gt, taps.final_est); a.ok) fig.ate_final = a.stats.rmse;
  fig.fallback_frame = taps.fallback_frame;
  fig.fallback_velocity = taps.fallback_velocity;
  if (fig.maps && taps.map && taps.meshes.size() == 3) {
    fig.reintegrated = taps.map->frames_reintegrated;
    fig.fused = taps.map->frames_integrated;
    fig.reintegrate_ms = taps.map->reintegrate_ms;
    fig.store_bytes = taps.map->store_bytes;
    fig.store_ms = taps.map->store_ms;
    const std::vector<Eigen::Vector3d> ref = vertices_of(*taps.meshes.at("fuse_gt"));
    const bench::PointGrid ref_grid(ref, 0.05);
#ifdef RGBDFLOW_HAVE_SYNTH
    std::optional<synth::Scene> scene;
    if (name == "corridor" || name == "room") {
      synth::SequenceOptions so;
      so.kind = synth::parse_scene_kind(name);
      scene = synth::Sequence(so).static_scene();
    }
#endif
    for (const auto& [node, out] : {std::pair<const char*, MapFigures*>{"fuse_streaming", &fig.map_streaming},
                                    {"fuse", &fig.map_final},
                                    {"fuse_gt", &fig.map_gt}}) {
      const std::vector<Eigen::Vector3d> v = vertices_of(*taps.meshes.at(node));
      const bench::PointGrid grid(v, 0.05);
      out->vertices = v.size();
      out->to_ref = mean_nearest(v, ref_grid, &out->off_ref);
      out->from_ref = mean_nearest(ref, grid, &out->missed);
      if (out->to_ref >= 0 && out->from_ref >= 0) out->chamfer = 0.5 * (out->to_ref + out->from_ref);
#ifdef RGBDFLOW_HAVE_SYNTH
      if (scene && !v.empty()) {
        double sum = 0;
        for (const auto& p : v) sum += std::min(kMapCap, synth::distance_to_surface(*scene, p));
        out->to_truth = sum / static_cast<double>(v.size());
      }
#endif
    }
  }
  write_per_frame(taps, out_dir + "/per_frame.csv");
  const auto json_int = [&](const char* key) {
    const auto at = taps.trajectory_json.find(std::string("\"") + key + "\": ");
    return at == std::string::npos ? -1 : std::atoi(taps.trajectory_json.c_str() + at + std::strlen(key) + 4);
  };
  fig.edges_used = json_int("colour_edges_used");
  fig.edges_refused = json_int("colour_edges_refused");
  fig.chains_refused = json_int("chains_refused");
  fig.lag_releases = json_int("lag_releases");
  fig.trajectory_summary = taps.trajectory_summary;
  if (!taps.loops_json.empty()) {
    const auto loops_number = [&](const char* key) {
      const auto at = taps.loops_json.find(std::string("\"") + key + "\": ");
      return at == std::string::npos ? -1.0 : std::atof(taps.loops_json.c_str() + at + std::strlen(key) + 4);
    };
    fig.loops_found = static_cast<int>(loops_number("loops"));
    fig.loops_refused = static_cast<int>(loops_number("refused_total"));
    fig.loop_cpu_ms = loops_number("cpu_ms_per_keyframe");
    fig.loop_edges = json_int("loop_edges");
    fig.loops_summary = taps.loops_summary;
  }
  // Each closure against the ground truth of its two frames.
  for (const auto& l : taps.loops) {
    const auto a = taps.gt.find(l.ref_seq), b = taps.gt.find(l.cur_seq);
    if (a == taps.gt.end() || b == taps.gt.end()) continue;
    const Eigen::Isometry3d truth = a->second.second.inverse() * b->second.second;
    const Eigen::Isometry3d e = truth.inverse() * l.T_ref_cur;
    const double t_mm = e.translation().norm() * 1e3,
                 r_deg = Eigen::AngleAxisd(e.linear()).angle() * 180 / M_PI;
    fig.loop_err_mm_max = std::max(fig.loop_err_mm_max, t_mm);
    fig.loop_err_deg_max = std::max(fig.loop_err_deg_max, r_deg);
    // The depth-only trajectory over the same pair, for comparison.
    double d_mm = -1, d_deg = -1;
    const auto ia = taps.icp_by_seq.find(l.ref_seq), ib = taps.icp_by_seq.find(l.cur_seq);
    if (ia != taps.icp_by_seq.end() && ib != taps.icp_by_seq.end()) {
      const Eigen::Isometry3d d = truth.inverse() * (ia->second.inverse() * ib->second);
      d_mm = d.translation().norm() * 1e3;
      d_deg = Eigen::AngleAxisd(d.linear()).angle() * 180 / M_PI;
    }
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s%llu->%llu %.1f mm / %.2f deg (depth only %.1f mm / %.2f deg)",
                  fig.loop_errors.empty() ? "" : ", ", static_cast<unsigned long long>(l.ref_seq),
                  static_cast<unsigned long long>(l.cur_seq), t_mm, r_deg, d_mm, d_deg);
    fig.loop_errors += buf;
  }
  // Poses placed with a colour scale: inside the span of a chain with a valid
  // registration (from its first to its last keyframe), where the chain's colour edges
  // hold the pose graph, or composed by eq. 11 ("sfm:...", final: eq11).
  {
    std::set<std::string> registered;
    for (const auto& [seq, r] : taps.regs)
      if (r.valid && taps.ties.count(seq)) registered.insert(taps.ties.at(seq).sfm_frame);
    std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> spans;  // chain -> first, last keyframe
    for (const auto& [seq, t] : taps.ties)
      if (registered.count(t.sfm_frame)) {
        auto [it, fresh] = spans.try_emplace(t.sfm_frame, t.ref_seq, t.cur_seq);
        it->second.first = std::min({it->second.first, t.ref_seq, t.cur_seq});
        it->second.second = std::max({it->second.second, t.ref_seq, t.cur_seq});
      }
    const auto colour_placed = [&](std::uint64_t seq, const std::string& src) {
      if (src.rfind("sfm:", 0) == 0) return true;
      if (src.rfind("graph:", 0) != 0) return false;
      for (const auto& [chain, span] : spans)
        if (span.first <= seq && seq <= span.second) return true;
      return false;
    };
    fig.colour_final = 0;
    for (const auto& [seq, src] : taps.final_source) fig.colour_final += colour_placed(seq, src) ? 1 : 0;
    fig.colour_frames = 0;
    for (const auto& [seq, e] : taps.est_by_seq) fig.colour_frames += colour_placed(seq, e.second) ? 1 : 0;
  }

  for (const auto& [seq, r] : taps.regs) {
    std::fprintf(
        stderr,
        "  registration at keyframe %llu: %s; %s; scale %.5f, T_depth_sfm %.2f deg, %.1f mm, %d points\n",
        static_cast<unsigned long long>(seq), r.valid ? "valid" : "invalid", r.status.c_str(), r.scale,
        Eigen::AngleAxisd(r.T_depth_sfm.linear()).angle() * 180 / M_PI,
        r.T_depth_sfm.translation().norm() * 1e3,
        r.iterations.empty() ? 0 : r.iterations.back().check_points);
  }
  // The last valid registration and the SFM chain it belongs to.
  const Registration* last = nullptr;
  std::uint64_t last_seq = 0;
  for (const auto& [seq, r] : taps.regs)
    if (r.valid) {
      last = &r;
      last_seq = seq;
    }
  std::map<std::string, int> chains;
  for (const auto& [seq, t] : taps.ties) ++chains[t.sfm_frame];
  fig.chains = static_cast<int>(chains.size());
  if (!last || !taps.ties.count(last_seq)) return fig;
  fig.scale = last->scale;
  if (!last->iterations.empty()) {
    fig.reg_err = last->iterations.back().mean_abs_error_m;
    fig.reg_points = last->iterations.back().check_points;
  }
  const Eigen::Isometry3d T_depth_color = taps.T_color_depth.inverse();
  // A chain's SFM keyframe centres (colour camera) and the true colour-camera centres, in
  // keyframe order: the origin first (when it has ground truth), then every keyframe that has.
  const auto centres = [&](const std::string& chain, std::vector<Eigen::Vector3d>& sfm,
                           std::vector<Eigen::Vector3d>& truth) {
    bool origin = false;
    for (const auto& [seq, t] : taps.ties) {
      if (t.sfm_frame != chain) continue;
      if (!origin && taps.gt.count(t.ref_seq)) {  // the chain's first keyframe is its origin
        sfm.push_back(Eigen::Vector3d::Zero());
        truth.push_back((taps.gt.at(t.ref_seq).second * T_depth_color).translation());
        origin = true;
      }
      if (!taps.gt.count(t.cur_seq)) continue;
      sfm.push_back(t.T_sfm_cur.translation());
      truth.push_back((taps.gt.at(t.cur_seq).second * T_depth_color).translation());
    }
  };
  // Every registered chain against its own keyframes' ground truth; the table's scale
  // error is that of the last valid registration's chain.
  std::map<std::string, const Registration*> chain_reg;  // chain -> its last valid registration
  for (const auto& [seq, r] : taps.regs)
    if (r.valid && taps.ties.count(seq)) chain_reg[taps.ties.at(seq).sfm_frame] = &r;
  const std::string chain = taps.ties.at(last_seq).sfm_frame;  // the last valid registration's
  for (const auto& [name_c, reg] : chain_reg) {
    std::vector<Eigen::Vector3d> cs, ct;
    centres(name_c, cs, ct);
    if (cs.size() < 3) continue;
    Figures::ChainScale c;
    c.chain = name_c;
    c.scale = reg->scale;
    c.scale_true = eval::align_points(cs, ct, true).scale;
    if (name_c == chain) {
      fig.scale_true = c.scale_true;
      fig.scale_err = std::abs(fig.scale - fig.scale_true) / fig.scale_true;
    }
    const auto half = static_cast<long>(cs.size() / 2);
    if (half >= 3 && static_cast<long>(cs.size()) - half >= 3) {
      c.half_true[0] =
          eval::align_points({cs.begin(), cs.begin() + half}, {ct.begin(), ct.begin() + half}, true).scale;
      c.half_true[1] =
          eval::align_points({cs.begin() + half, cs.end()}, {ct.begin() + half, ct.end()}, true).scale;
    }
    std::vector<double> errs;
    for (std::size_t i = 1; i < cs.size(); ++i) {
      const double b_sfm = (cs[i] - cs[i - 1]).norm(), b_true = (ct[i] - ct[i - 1]).norm();
      if (b_sfm > 0 && b_true > 0) errs.push_back(std::abs(c.scale * b_sfm / b_true - 1));
    }
    std::sort(errs.begin(), errs.end());
    c.pairs = static_cast<int>(errs.size());
    if (!errs.empty()) {
      c.pair_median = errs[errs.size() / 2];
      c.pair_p90 = errs[std::min(errs.size() - 1, errs.size() * 9 / 10)];
    }
    fig.chain_scales.push_back(c);
  }
#ifdef RGBDFLOW_HAVE_SYNTH
  if (fig.scale_true > 0 && (name == "corridor" || name == "room")) {
    synth::SequenceOptions so;
    so.kind = synth::parse_scene_kind(name);
    const synth::Sequence seqn(so);
    const synth::Scene scene = seqn.scene_at(0);
    std::map<std::uint64_t, Eigen::Isometry3d> T_sfm;  // keyframe -> colour camera, SFM units
    double sum_d = 0, sum_s = 0, sum_ray = 0, sum_ray_scaled = 0, sum_pair_dev = 0;
    long n = 0, n_ray = 0, pairs = 0;
    for (const auto& [seq, t] : taps.ties) {
      if (t.sfm_frame != chain) continue;
      if (T_sfm.empty()) T_sfm[t.ref_seq] = Eigen::Isometry3d::Identity();
      T_sfm[t.cur_seq] = t.T_sfm_cur;
      if (!T_sfm.count(t.ref_seq) || !taps.gt.count(t.ref_seq)) continue;
      const Eigen::Isometry3d& T_wd = taps.gt.at(t.ref_seq).second;
      const Eigen::Isometry3d T_wc = T_wd * T_depth_color;
      const Eigen::Isometry3d T_ref_sfm = T_sfm.at(t.ref_seq).inverse();
      for (std::size_t i = 0; i < t.sfm.size() && i < t.depth.size(); i += 7) {
        sum_d += synth::distance_to_surface(scene, T_wd * t.depth[i]);
        Eigen::Vector3d x = T_ref_sfm * t.sfm[i];  // ref colour camera, SFM units
        sum_s += synth::distance_to_surface(scene, T_wc * (fig.scale_true * x));
        ++n;
      }
      std::vector<double> ratio, range, angle;
      const Eigen::Vector3d c_ref = T_sfm.at(t.ref_seq).translation(), c_cur = t.T_sfm_cur.translation();
      for (const auto& p : t.sfm) {
        const Eigen::Vector3d x = fig.scale_true * (T_ref_sfm * p);
        angle.push_back(
            std::acos(std::clamp((p - c_ref).normalized().dot((p - c_cur).normalized()), -1.0, 1.0)) * 180 /
            M_PI);
        const double r_true = ray_depth(scene, T_wc.translation(), T_wc.linear() * x.normalized());
        if (r_true <= 0) continue;
        ratio.push_back(x.norm() / r_true);
        range.push_back(r_true);
      }
      if (ratio.size() >= 5) {
        const double med = median_of(ratio);
        sum_pair_dev += std::abs(med - 1);
        ++pairs;
        for (std::size_t i = 0; i < ratio.size(); ++i) {
          sum_ray += std::abs(ratio[i] - 1) * range[i];
          sum_ray_scaled += std::abs(ratio[i] / med - 1) * range[i];
          const int b = angle[i] < 3 ? 0 : angle[i] < 6 ? 1 : angle[i] < 12 ? 2 : 3;
          ++fig.bin_n[b];
          fig.bin_abs[b] += std::abs(ratio[i] - 1) * range[i];
          fig.bin_signed[b] += (ratio[i] - 1) * range[i];
          ++n_ray;
        }
      }
    }
    if (n > 0) {
      fig.tie_depth_err = sum_d / n;
      fig.tie_sfm_err = sum_s / n;
    }
    if (n_ray > 0) {
      fig.ray_err = sum_ray / n_ray;
      fig.ray_err_pair_scaled = sum_ray_scaled / n_ray;
      fig.pair_scale_dev = sum_pair_dev / pairs;
    }
  }
#endif
  return fig;
}

#ifdef RGBDFLOW_HAVE_OPEN3D
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The peer on the same frames: Open3D's hybrid (photometric + geometric) RGB-D odometry,
// frame to frame (ComputeRGBDOdometry with its default options, identity initial guess),
// chained from the first frame's ground truth. A graph with the pipeline's camera node alone
// feeds it.
void run_open3d(const std::string& graph_yaml, const std::vector<std::string>& overrides, Figures& fig) {
  Registry registry;
  PluginLoader plugins;
  LoadOptions lo;
  lo.loader = &plugins;
  for (const auto& o : overrides)
    if (o.rfind("camera.", 0) == 0) lo.overrides.push_back(o);  // the same frames as the pipeline's
  GraphDef graph;
  try {
    YAML::Node peer;
    peer["graph"] = "open3d_peer";
    peer["nodes"]["camera"] = YAML::Load(graph_yaml)["nodes"]["camera"];
    YAML::Emitter text;
    text << peer;
    graph = load_graph_string(text.c_str(), registry, lo, "peer");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "open3d peer: %s\n", e.what());
    return;
  }
  std::vector<eval::TimedPose> gt, est;
  std::shared_ptr<open3d::geometry::RGBDImage> prev;
  Eigen::Isometry3d T_world = Eigen::Isometry3d::Identity();
  ExecutorOptions eo;
  eo.threads = 1;
  eo.enable_extensions = false;
  eo.taps.push_back(
      {"camera.frame", [&](const Packet& p) {
         const auto f = p.as<RgbdFrame>();
         if (!f || !f->T_world_camera_gt || f->depth.empty()) return;
         const PinholeCamera& k = f->depth_camera;
         open3d::geometry::Image depth, color;
         depth.Prepare(f->depth.cols, f->depth.rows, 1, 4);
         for (int y = 0; y < f->depth.rows; ++y)
           std::memcpy(depth.data_.data() + 4 * static_cast<std::size_t>(y) * f->depth.cols,
                       f->depth.ptr<float>(y), 4 * static_cast<std::size_t>(f->depth.cols));
         color.Prepare(f->color.cols, f->color.rows, 3, 1);
         for (int y = 0; y < f->color.rows; ++y)
           for (int x = 0; x < f->color.cols; ++x) {
             const auto& px = f->color.at<cv::Vec3b>(y, x);
             std::uint8_t* q = color.data_.data() + 3 * (static_cast<std::size_t>(y) * f->color.cols + x);
             q[0] = px[2];
             q[1] = px[1];
             q[2] = px[0];
           }
         auto cur = open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, 4.0, true);
         if (!prev) {
           T_world = *f->T_world_camera_gt;
         } else {
           const open3d::camera::PinholeCameraIntrinsic K(k.width, k.height, k.fx, k.fy, k.cx, k.cy);
           const double c0 = cpu_seconds();
           const auto [ok, T, info] = open3d::pipelines::odometry::ComputeRGBDOdometry(
               *cur, *prev, K, Eigen::Matrix4d::Identity(),
               open3d::pipelines::odometry::RGBDOdometryJacobianFromHybridTerm(),
               open3d::pipelines::odometry::OdometryOption());
           fig.o3d_cpu_s += cpu_seconds() - c0;
           if (ok) {
             Eigen::Isometry3d T_prev_cur(T);
             T_world = T_world * T_prev_cur;
             T_world.linear() = Eigen::Quaterniond(T_world.linear()).normalized().toRotationMatrix();
           } else {
             ++fig.o3d_failures;  // the pose stays (identity motion)
           }
         }
         prev = cur;
         gt.push_back({f->stamp_s, *f->T_world_camera_gt});
         est.push_back({f->stamp_s, T_world});
       }});
  try {
    Executor ex(graph, registry, eo);
    const RunResult rr = ex.run();
    if (rr.status != RunStatus::kOk) {
      std::fprintf(stderr, "open3d peer: %s\n", rr.error.c_str());
      return;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "open3d peer: %s\n", e.what());
    return;
  }
  if (const auto a = eval::evaluate_ate(gt, est); a.ok) fig.ate_o3d = a.stats.rmse;
}
#endif

std::string replace_camera(std::string yaml, const std::string& block) {
  const std::string from =
      "    type: synthetic_rgbd\n    params: { scene: corridor, depth_max_m: 3.0, seed: 7 }\n";
  const auto at = yaml.find(from);
  if (at == std::string::npos) return {};
  return yaml.replace(at, from.size(), block);
}

}  // namespace

int main(int argc, char** argv) {
  const char* src = std::getenv("RGBDFLOW_SOURCE_DIR");
  const std::string examples = std::string(src ? src : RGBDFLOW_SOURCE_DIR_DEFAULT) + "/examples/";
  std::string graph_file = examples + "enhanced_rgbd_mapping.yaml";
  std::string tum_graph_file = examples + "enhanced_rgbd_mapping_tum.yaml";
  std::string data =
      std::getenv("RGBDFLOW_TEST_DATA") ? std::getenv("RGBDFLOW_TEST_DATA") : "/work/shared/data";
  std::string only;
  int threads = 2;
  [[maybe_unused]] bool no_peer = false;  // read only with Open3D
  bool maps = true;                       // --maps off: no map variants (the pipeline alone)
  std::vector<std::string> extra;         // --set node.param=value, every sequence
  std::vector<int> starts;                // --starts 0,2,4,10: recordings from these first frames
  bool reversed = false;                  // --reversed: each recording also played backwards
  const char* usage =
      "usage: bench_mapping_accuracy [--graph FILE] [--graph-tum FILE|swap] [--data DIR]\n"
      "         [--only corridor|room|kitchen-50|kitchen-300] [--threads N] [--peer off] [--maps off]\n"
      "         [--set node.param=value]... [--starts 0,2,4,10] [--reversed]\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s", usage);
      return 0;
    }
    if (a == "--reversed") {
      reversed = true;
      continue;
    }
    static const std::set<std::string> with_value = {
        "--graph", "--graph-tum", "--data", "--only", "--threads", "--set", "--peer", "--maps", "--starts"};
    if (with_value.count(a) == 0 || i + 1 >= argc) {
      std::fprintf(stderr, "%s: %s\n%s", a.c_str(), with_value.count(a) ? "needs a value" : "unknown option",
                   usage);
      return 1;
    }
    const std::string v = argv[++i];
    if (a == "--graph") graph_file = v;
    if (a == "--graph-tum") tum_graph_file = v;
    if (a == "--data") data = v;
    if (a == "--only") only = v;
    if (a == "--threads") threads = std::atoi(v.c_str());
    if (a == "--set") extra.push_back(v);
    if (a == "--peer") no_peer = v == "off";
    if (a == "--maps") maps = v != "off";
    if (a == "--starts") {  // the recordings again from these first frames: how much one start says
      std::stringstream list(v);
      for (std::string n; std::getline(list, n, ',');)
        if (!n.empty()) starts.push_back(std::max(0, std::atoi(n.c_str())));
    }
  }
  const std::string yaml = read_file(graph_file);
  if (yaml.empty()) {
    std::fprintf(stderr, "cannot read %s\n", graph_file.c_str());
    return 1;
  }
  // A synthetic scene runs the main graph with its camera's scene swapped; a recording
  // runs the TUM example graph as a user does, its folder given by RGBDFLOW_TUM.
  struct Case {
    std::string name, graph_file, graph;  ///< graph_file as printed; graph: its text
    std::string source;                   ///< the file the text was read from (errors name it)
    std::string tum_folder;               ///< RGBDFLOW_TUM while it runs (recordings)
    std::vector<std::string> overrides;   ///< per-sequence parameters (node.param=value)
  };
  std::vector<Case> cases;
  for (const std::string scene : {"corridor", "room"}) {
    const std::string g = replace_camera(
        yaml, "    type: synthetic_rgbd\n    params: { scene: " + scene + ", depth_max_m: 3.0, seed: 7 }\n");
    if (g.empty()) {
      std::fprintf(stderr, "the camera block of %s changed; update the benchmark\n", graph_file.c_str());
      return 1;
    }
    cases.push_back({scene, graph_file, g, graph_file, {}, {}});
  }
  const bool swap = tum_graph_file == "swap";
  const std::string tum_yaml = swap ? std::string() : read_file(tum_graph_file);
  for (const std::string seq : {"kitchen-50", "kitchen-300"}) {
    if (!std::filesystem::exists(data + "/" + seq)) {
      std::printf("(%s not found under %s: skipped)\n", seq.c_str(), data.c_str());
      continue;
    }
    if (!swap && tum_yaml.empty()) {
      std::fprintf(stderr, "cannot read %s\n", tum_graph_file.c_str());
      return 1;
    }
    std::vector<std::pair<std::string, std::string>> variants{{seq, data + "/" + seq}};
    if (reversed) {
      const std::string folder =
          (std::filesystem::temp_directory_path() / "rgbdflow_reversed" / seq).string();
      if (const std::string e = write_reversed(data + "/" + seq, folder); !e.empty()) {
        std::fprintf(stderr, "--reversed: %s\n", e.c_str());
        return 1;
      }
      variants.emplace_back(seq + "-reversed", folder);
    }
    for (const auto& [name, folder] : variants) {
      if (swap)  // the synthetic graph with its camera swapped, depth cut at 3 m
        cases.push_back({name,
                         graph_file + " (camera: tum_rgbd)",
                         replace_camera(yaml, "    type: tum_rgbd\n    params: { path: \"" + folder +
                                                  "\", depth_max_m: 3.0 }\n"),
                         graph_file,
                         {},
                         {}});
      else
        cases.push_back({name, tum_graph_file, tum_yaml, tum_graph_file, folder, {}});
      // The same frames from later first frames (row "seq@N"): each start a sample of how
      // the graph does on this recording, not only the one the default start gives.
      const Case base = cases.back();
      for (const int n : starts) {
        if (n == 0) continue;
        Case c = base;
        c.name = name + "@" + std::to_string(n);
        c.overrides.push_back("camera.start=" + std::to_string(n));
        cases.push_back(std::move(c));
      }
    }
  }
  std::vector<Figures> figs;
  std::set<std::string> graphs_run;
  for (const auto& c : cases) {
    if (!only.empty() && c.name != only && c.name.rfind(only + "@", 0) != 0 &&
        c.name.rfind(only + "-reversed", 0) != 0)
      continue;
    if (!c.tum_folder.empty()) ::setenv("RGBDFLOW_TUM", c.tum_folder.c_str(), 1);
    graphs_run.insert(c.graph_file);
    const std::string out =
        (std::filesystem::temp_directory_path() / ("rgbdflow_accuracy_" + c.name)).string();
    std::fprintf(stderr, "running %s ...\n", c.name.c_str());
    std::vector<std::string> overrides = c.overrides;
    overrides.insert(overrides.end(), extra.begin(), extra.end());
    figs.push_back(run(c.name, c.source, c.graph, overrides, out, threads, maps));
#ifdef RGBDFLOW_HAVE_OPEN3D
    if (!no_peer) {
      std::fprintf(stderr, "running Open3D hybrid odometry on %s ...\n", c.name.c_str());
      run_open3d(c.graph, overrides, figs.back());
    }
#endif
    for (const auto& o : overrides) figs.back().params += (figs.back().params.empty() ? "" : ", ") + o;
  }
  std::string run_files;
  for (const auto& f : graphs_run) run_files += (run_files.empty() ? "" : ", ") + f;
  std::printf("\n# Enhanced RGB-D mapping accuracy (%s)\n\n", run_files.c_str());
  std::printf(
      "| sequence | frames | ATE mm streaming | ATE mm final | ATE mm depth only | ATE mm Open3D hybrid "
      "(frame to frame) | final / Open3D | final / depth only | depth fallbacks frame / velocity | frames "
      "placed with colour scale, streaming / final | colour edges used / refused (chains refused) | "
      "streaming poses released by the lag bound | keyframe pairs | SFM chains | scale error %% (< 0.5) | "
      "reg. mean abs err X / Y / Z mm (< 10) | check "
      "points | pipeline frames/s (wall, under load) | Open3D CPU ms/frame | loops found / in the final "
      "graph / candidates refused | loop closure CPU ms/keyframe |\n");
  std::printf(
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|--"
      "-:|"
      "\n");
  for (const auto& f : figs) {
    if (!f.ran) {
      std::printf("| %s | failed: %s |\n", f.name.c_str(), f.error.c_str());
      continue;
    }
    char scale[64] = "no scale accepted", reg[96] = "-", o3d[32] = "-", ratio[32] = "-", o3d_ms[32] = "-",
         loops[64] = "-", loop_ms[32] = "-";
    if (f.loops_found >= 0) {
      std::snprintf(loops, sizeof loops, "%d / %d / %d", f.loops_found, f.loop_edges, f.loops_refused);
      std::snprintf(loop_ms, sizeof loop_ms, "%.1f", f.loop_cpu_ms);
    }
    if (f.scale_err >= 0) std::snprintf(scale, sizeof scale, "%.3f", f.scale_err * 100);
    if (f.reg_err.x() >= 0)
      std::snprintf(reg, sizeof reg, "%.2f / %.2f / %.2f", f.reg_err.x() * 1e3, f.reg_err.y() * 1e3,
                    f.reg_err.z() * 1e3);
    if (f.ate_o3d >= 0) {
      std::snprintf(o3d, sizeof o3d, "%.1f%s", f.ate_o3d * 1e3,
                    f.o3d_failures ? (" (" + std::to_string(f.o3d_failures) + " failed)").c_str() : "");
      std::snprintf(ratio, sizeof ratio, "%.2f", f.ate_final / f.ate_o3d);
      std::snprintf(o3d_ms, sizeof o3d_ms, "%.0f", f.o3d_cpu_s / std::max(1, f.frames - 1) * 1e3);
    }
    std::printf(
        "| %s | %d | %.1f | %.1f | %.1f | %s | %s | %.2f | %d / %d | %d / %d | %d / %d (%d) | %d | %d | %d | "
        "%s "
        "| %s | %d | %.1f | %s | %s | %s |\n",
        f.name.c_str(), f.frames, f.ate * 1e3, f.ate_final * 1e3, f.ate_icp * 1e3, o3d, ratio,
        f.ate_final / f.ate_icp, f.fallback_frame, f.fallback_velocity, f.colour_frames, f.colour_final,
        f.edges_used, f.edges_refused, f.chains_refused, f.lag_releases, f.keyframes, f.chains, scale, reg,
        f.reg_points, f.frames / std::max(1e-9, f.seconds), o3d_ms, loops, loop_ms);
  }
  // Over the starts of each recording: the spread of its figures, and how often the
  // streaming and the final trajectory are not worse than depth tracking alone.
  for (const auto& base : figs) {
    if (!base.ran || base.name.find('@') != std::string::npos || starts.empty()) continue;
    std::vector<const Figures*> group{&base};
    for (const auto& f : figs)
      if (f.ran && f.name.rfind(base.name + "@", 0) == 0) group.push_back(&f);
    if (group.size() < 2) continue;
    double sum[3] = {0, 0, 0}, worst[3] = {0, 0, 0};
    int stream_ok = 0, final_ok = 0;
    for (const Figures* f : group) {
      const double v[3] = {f->ate, f->ate_final, f->ate_icp};
      for (int k = 0; k < 3; ++k) {
        sum[k] += v[k];
        worst[k] = std::max(worst[k], v[k]);
      }
      stream_ok += f->ate <= f->ate_icp;
      final_ok += f->ate_final <= f->ate_icp;
    }
    const double n = static_cast<double>(group.size());
    std::printf(
        "\n%s over %zu starts: ATE mm streaming mean %.1f / worst %.1f, final %.1f / %.1f, depth only %.1f / "
        "%.1f; streaming <= depth only in %d, final <= depth only in %d of %zu\n",
        base.name.c_str(), group.size(), sum[0] / n * 1e3, worst[0] * 1e3, sum[1] / n * 1e3, worst[1] * 1e3,
        sum[2] / n * 1e3, worst[2] * 1e3, stream_ok, final_ok, group.size());
  }
  bool any_map = false;
  for (const auto& f : figs) any_map = any_map || f.maps;
  if (any_map) {
    std::printf(
        "\n## The map: streaming vs re-integrated at the final poses (fuse), against the map at the true "
        "poses\n\n| sequence | map | Chamfer mm to the true-pose map | mesh -> it mm | it -> mesh mm | mesh "
        "vertices farther than 20 cm from it %% | its vertices farther than 20 cm from the mesh %% | mesh -> "
        "exact "
        "surface mm | vertices |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
    const auto mm = [](double m) {
      char b[32] = "-";
      if (m >= 0) std::snprintf(b, sizeof b, "%.2f", m * 1e3);
      return std::string(b);
    };
    for (const auto& f : figs) {
      if (!f.maps) continue;
      for (const auto& [label, m] :
           {std::pair<const char*, const MapFigures*>{"streaming poses", &f.map_streaming},
            {"re-integrated, final poses", &f.map_final},
            {"true poses (reference)", &f.map_gt}})
        std::printf("| %s | %s | %s | %s | %s | %.2f | %.2f | %s | %zu |\n", f.name.c_str(), label,
                    mm(m->chamfer).c_str(), mm(m->to_ref).c_str(), mm(m->from_ref).c_str(), m->off_ref * 100,
                    m->missed * 100, mm(m->to_truth).c_str(), m->vertices);
    }
    std::printf(
        "\n| sequence | frames fused / re-integrated | re-integration ms (wall, under load) | ms per frame | "
        "keeping CPU ms per frame (while streaming) | kept KB per frame | kept MB "
        "|\n|---|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& f : figs) {
      if (!f.maps) continue;
      const double n = static_cast<double>(std::max<std::int64_t>(1, f.reintegrated));
      std::printf("| %s | %lld / %lld | %.0f | %.2f | %.2f | %.0f | %.1f |\n", f.name.c_str(),
                  static_cast<long long>(f.fused), static_cast<long long>(f.reintegrated), f.reintegrate_ms,
                  f.reintegrate_ms / n, f.store_ms / n, static_cast<double>(f.store_bytes) / n / 1024.0,
                  static_cast<double>(f.store_bytes) / (1024.0 * 1024.0));
    }
  }
  for (const auto& f : figs)
    if (!f.trajectory_summary.empty()) std::printf("\n%s: %s", f.name.c_str(), f.trajectory_summary.c_str());
  for (const auto& f : figs)
    if (!f.loops_summary.empty()) std::printf("\n%s: %s", f.name.c_str(), f.loops_summary.c_str());
  for (const auto& f : figs)
    if (!f.loop_errors.empty())
      std::printf(
          "\n%s loop closures against the ground truth, and the depth-only trajectory over the same "
          "pairs (max %.1f mm / %.2f deg): %s\n",
          f.name.c_str(), f.loop_err_mm_max, f.loop_err_deg_max, f.loop_errors.c_str());
  for (const auto& f : figs)
    if (f.tie_depth_err >= 0)
      std::printf(
          "\n%s tie points, mean distance to the true surface: depth partner %.2f mm, SFM point "
          "(true pose and scale of its ref keyframe) %.2f mm",
          f.name.c_str(), f.tie_depth_err * 1e3, f.tie_sfm_err * 1e3);
  for (const auto& f : figs)
    for (const auto& c : f.chain_scales) {
      char halves[48] = "-";
      if (c.half_true[0] > 0)
        std::snprintf(halves, sizeof halves, "%.5f / %.5f", c.half_true[0], c.half_true[1]);
      std::printf(
          "\n%s chain %s: accepted scale %.5f, true %.5f over its keyframes (first / second half %s); "
          "against "
          "each of its %d keyframe pairs' true baseline / SFM baseline |error| median %.2f %%, 90 %% %.2f %%",
          f.name.c_str(), c.chain.c_str(), c.scale, c.scale_true, halves, c.pairs, c.pair_median * 100,
          c.pair_p90 * 100);
    }
  for (const auto& f : figs)
    if (f.ray_err >= 0)
      std::printf(
          "\n%s SFM tie points along their ray vs the true range: mean |error| %.2f mm; per-pair "
          "median range ratio off by %.3f %% (mean over pairs); per-point |error| with each pair's "
          "median divided out %.2f mm",
          f.name.c_str(), f.ray_err * 1e3, f.pair_scale_dev * 100, f.ray_err_pair_scaled * 1e3);
  for (const auto& f : figs)
    if (f.ray_err >= 0) {
      std::printf("\n%s range error by ray angle (points, mean |err| / mean signed err mm):", f.name.c_str());
      const char* bins[4] = {"< 3 deg", "3-6", "6-12", ">= 12"};
      for (int b = 0; b < 4; ++b)
        std::printf(" %s: %ld, %.2f / %+.2f;", bins[b], f.bin_n[b],
                    f.bin_n[b] ? f.bin_abs[b] / f.bin_n[b] * 1e3 : 0.0,
                    f.bin_n[b] ? f.bin_signed[b] / f.bin_n[b] * 1e3 : 0.0);
    }
  for (const auto& f : figs)
    if (!f.params.empty()) std::printf("\n%s parameters: %s", f.name.c_str(), f.params.c_str());
  std::printf("\n");
  return 0;
}
