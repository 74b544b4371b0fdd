// Benchmark: rgbdflow vdb_fusion (OpenVDB, block-projective, TBB) against Open3D 0.16
// ScalableTSDFVolume on the CPU, same frames, voxel size, truncation and depth range,
// colour integrated by both. Each method runs in its own forked child (one at a
// time): per-frame integration time, peak memory (getrusage ru_maxrss of the child
// via wait4, and VmHWM after integration minus VmRSS before it), active voxels,
// mesh time and size. The parent then scores the meshes: on the synthetic room
// against the exact surfaces (accuracy, completeness, Chamfer), on kitchen-50 the
// Chamfer distance between the two meshes.
//
//   vdb_bench [--frames 60] [--voxel 0.01] [--trunc 0.04] [--depth-max 3.0]
//             [--data /work/shared/data] [--only room|kitchen] [--threads N]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <open3d/pipelines/integration/UniformTSDFVolume.h>
#include <tbb/global_control.h>
#include <opencv2/core.hpp>

#include "rgbdflow/io/tum_dataset.hpp"
#include "rgbdflow/synthetic/render.hpp"
#include "rgbdflow/synthetic/scene.hpp"
#include "vdb_fusion/algo/tsdf_volume.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using rgbdflow::vdb::Intrinsics;

struct Config {
  int frames = 60;
  double voxel = 0.01, trunc = 0.04, depth_max = 3.0;
  std::string data = "/work/shared/data";
  std::string only;
  int threads = 0;  ///< 0: all hardware threads
};

struct Dataset {
  std::string name;
  Intrinsics K;
  std::vector<cv::Mat> depth;  // CV_32FC1 [m], 0 beyond depth_max
  std::vector<cv::Mat> bgr;    // CV_8UC3
  std::vector<Eigen::Isometry3d> T_world_camera;
  std::vector<std::shared_ptr<open3d::geometry::RGBDImage>> o3d;  // prepared, not timed
  const rgbdflow::synth::Scene* truth = nullptr;
  std::vector<Eigen::Vector3d> truth_samples;
};

struct Result {  // sent from the child through a pipe (trivially copyable)
  bool ok = false;
  double ms_mean = 0, ms_median = 0, ms_max = 0;
  double rss_before_mb = 0, hwm_after_integration_mb = 0, maxrss_mb = 0;
  long long active_voxels = 0, blocks = 0;
  double mesh_ms = 0;
  long long vertices = 0, triangles = 0;
  double alloc_ms = 0, update_ms = 0;  ///< ours: mean split of the integration time
};

double kb_field(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + std::strlen(key)) / 1024.0;
  return 0;
}

void summarize(std::vector<double>& ms, Result& r) {
  std::sort(ms.begin(), ms.end());
  double s = 0;
  for (double x : ms) s += x;
  r.ms_mean = s / static_cast<double>(ms.size());
  r.ms_median = ms[ms.size() / 2];
  r.ms_max = ms.back();
}

void write_mesh(const std::string& path, const std::vector<Eigen::Vector3f>& v,
                const std::vector<Eigen::Vector3i>& t) {
  std::ofstream out(path, std::ios::binary);
  const std::uint64_t nv = v.size(), nt = t.size();
  out.write(reinterpret_cast<const char*>(&nv), 8);
  out.write(reinterpret_cast<const char*>(&nt), 8);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(nv * 12));
  out.write(reinterpret_cast<const char*>(t.data()), static_cast<std::streamsize>(nt * 12));
}
void read_mesh(const std::string& path, std::vector<Eigen::Vector3f>& v, std::vector<Eigen::Vector3i>& t) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t nv = 0, nt = 0;
  in.read(reinterpret_cast<char*>(&nv), 8);
  in.read(reinterpret_cast<char*>(&nt), 8);
  v.resize(nv);
  t.resize(nt);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(nv * 12));
  in.read(reinterpret_cast<char*>(t.data()), static_cast<std::streamsize>(nt * 12));
}

// ---- the two methods, each run inside a child -------------------------------------

Result run_ours(const Dataset& d, const Config& c, const std::string& mesh_path) {
  Result r;
  r.rss_before_mb = kb_field("VmRSS:");
  rgbdflow::vdb::TsdfOptions o;
  o.voxel_m = c.voxel;
  o.truncation_m = c.trunc;
  o.depth_max_m = c.depth_max;
  o.color = true;
  rgbdflow::vdb::TsdfVolume vol(o);
  std::optional<tbb::global_control> limit;
  if (c.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, c.threads);
  std::vector<double> ms;
  for (std::size_t i = 0; i < d.depth.size(); ++i) {
    rgbdflow::vdb::DepthObservation obs;
    obs.depth = d.depth[i];
    obs.depth_camera = d.K;
    obs.color = d.bgr[i];
    obs.color_camera = d.K;
    obs.T_world_camera = d.T_world_camera[i];
    const auto t0 = Clock::now();
    const auto ir = vol.integrate(obs);
    r.alloc_ms += ir.alloc_ms / static_cast<double>(d.depth.size());
    r.update_ms += ir.update_ms / static_cast<double>(d.depth.size());
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  r.hwm_after_integration_mb = kb_field("VmHWM:");
  summarize(ms, r);
  const auto st = vol.stats();
  r.active_voxels = st.active_voxels;
  r.blocks = st.leaf_count;
  const auto t0 = Clock::now();
  const rgbdflow::vdb::Mesh mesh = vol.extract_mesh();
  r.mesh_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  r.vertices = static_cast<long long>(mesh.vertices.size());
  r.triangles = static_cast<long long>(mesh.triangles.size());
  write_mesh(mesh_path, mesh.vertices, mesh.triangles);
  r.ok = true;
  return r;
}

Result run_open3d(const Dataset& d, const Config& c, const std::string& mesh_path) {
  using namespace open3d;
  Result r;
  r.rss_before_mb = kb_field("VmRSS:");
  pipelines::integration::ScalableTSDFVolume vol(c.voxel, c.trunc,
                                                 pipelines::integration::TSDFVolumeColorType::RGB8);
  const camera::PinholeCameraIntrinsic K(d.K.width, d.K.height, d.K.fx, d.K.fy, d.K.cx, d.K.cy);
  std::vector<double> ms;
  for (std::size_t i = 0; i < d.o3d.size(); ++i) {
    const Eigen::Matrix4d extrinsic = d.T_world_camera[i].inverse().matrix();  // world -> camera
    const auto t0 = Clock::now();
    vol.Integrate(*d.o3d[i], K, extrinsic);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  r.hwm_after_integration_mb = kb_field("VmHWM:");
  summarize(ms, r);
  r.blocks = static_cast<long long>(vol.volume_units_.size());
  for (const auto& [idx, unit] : vol.volume_units_)
    for (const auto& v : unit.volume_->voxels_) r.active_voxels += v.weight_ > 0 ? 1 : 0;
  const auto t0 = Clock::now();
  const auto mesh = vol.ExtractTriangleMesh();
  r.mesh_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  for (const auto& p : mesh->vertices_) v.push_back(p.cast<float>());
  for (const auto& f : mesh->triangles_) t.push_back(f);
  r.vertices = static_cast<long long>(v.size());
  r.triangles = static_cast<long long>(t.size());
  write_mesh(mesh_path, v, t);
  r.ok = true;
  return r;
}

template <class F>
Result in_child(F&& f) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const Result r = f();
    const ssize_t n = write(fds[1], &r, sizeof r);
    _exit(n == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  close(fds[1]);
  Result r;
  if (read(fds[0], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) r.ok = false;
  close(fds[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.maxrss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // kB on Linux
  return r;
}

// ---- mesh metrics ------------------------------------------------------------------

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  // closest point on triangle (Ericson, Real-Time Collision Detection 5.1.5)
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double den = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

/// Point-to-mesh distances through a hash grid of triangles (cell = cap); distances
/// above `cap` come back as `cap`.
class MeshDistance {
 public:
  MeshDistance(const std::vector<Eigen::Vector3f>& v, const std::vector<Eigen::Vector3i>& t, double cap)
      : v_(v), t_(t), cap_(cap) {
    for (std::size_t i = 0; i < t.size(); ++i) {
      Eigen::Vector3f lo = v[t[i][0]].cwiseMin(v[t[i][1]]).cwiseMin(v[t[i][2]]);
      Eigen::Vector3f hi = v[t[i][0]].cwiseMax(v[t[i][1]]).cwiseMax(v[t[i][2]]);
      const Eigen::Vector3i a = cell(lo.cast<double>()), b = cell(hi.cast<double>());
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z) grid_[key(x, y, z)].push_back(static_cast<int>(i));
    }
  }
  double operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = cell(p);
    double best = cap_;
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          auto it = grid_.find(key(c.x() + x, c.y() + y, c.z() + z));
          if (it == grid_.end()) continue;
          for (int i : it->second)
            best = std::min(
                best, point_triangle_distance(p, v_[t_[i][0]].cast<double>(), v_[t_[i][1]].cast<double>(),
                                              v_[t_[i][2]].cast<double>()));
        }
    return best;
  }

 private:
  Eigen::Vector3i cell(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cap_)),
                           static_cast<int>(std::floor(p.y() / cap_)),
                           static_cast<int>(std::floor(p.z() / cap_)));
  }
  static std::uint64_t key(int x, int y, int z) {
    return (static_cast<std::uint64_t>(x + (1 << 20)) << 42) |
           (static_cast<std::uint64_t>(y + (1 << 20)) << 21) | static_cast<std::uint64_t>(z + (1 << 20));
  }
  const std::vector<Eigen::Vector3f>& v_;
  const std::vector<Eigen::Vector3i>& t_;
  double cap_;
  std::unordered_map<std::uint64_t, std::vector<int>> grid_;
};

struct Accuracy {
  double acc = 0, comp = 0, chamfer = 0, recall = 0;
};

Accuracy against_truth(const Dataset& d, const std::vector<Eigen::Vector3f>& v,
                       const std::vector<Eigen::Vector3i>& t, double voxel) {
  Accuracy a;
  for (const auto& p : v) a.acc += rgbdflow::synth::distance_to_surface(*d.truth, p.cast<double>());
  a.acc /= std::max<std::size_t>(1, v.size());
  const MeshDistance md(v, t, 0.05);
  int within = 0;
  for (const auto& s : d.truth_samples) {
    const double e = md(s);
    a.comp += e;
    within += e <= voxel ? 1 : 0;
  }
  a.comp /= std::max<std::size_t>(1, d.truth_samples.size());
  a.recall = static_cast<double>(within) / std::max<std::size_t>(1, d.truth_samples.size());
  a.chamfer = 0.5 * (a.acc + a.comp);
  return a;
}

double mean_distance(const std::vector<Eigen::Vector3f>& from, const MeshDistance& to) {
  double s = 0;
  for (const auto& p : from) s += to(p.cast<double>());
  return s / std::max<std::size_t>(1, from.size());
}

// ---- datasets ----------------------------------------------------------------------

void prepare_open3d(Dataset& d) {
  for (std::size_t i = 0; i < d.depth.size(); ++i) {
    open3d::geometry::Image depth, color;
    depth.Prepare(d.K.width, d.K.height, 1, 4);
    std::memcpy(depth.data_.data(), d.depth[i].ptr(), d.depth[i].total() * 4);
    color.Prepare(d.bgr[i].cols, d.bgr[i].rows, 3, 1);
    const cv::Mat& bgr = d.bgr[i];
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x) {
        const auto& px = bgr.at<cv::Vec3b>(y, x);
        std::uint8_t* q = color.data_.data() + 3 * (y * bgr.cols + x);
        q[0] = px[2];
        q[1] = px[1];
        q[2] = px[0];
      }
    // depth already in metres and range-limited: scale 1, trunc beyond every value
    d.o3d.push_back(open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, 1e6, false));
  }
}

std::unique_ptr<rgbdflow::synth::Sequence> g_room;

bool load_room(Dataset& d, const Config& c) {
  using namespace rgbdflow::synth;
  SequenceOptions so;
  so.kind = SceneKind::kRoom;
  g_room = std::make_unique<Sequence>(so);
  SensorOptions sensor = default_sensor(SceneKind::kRoom);
  sensor.depth_max_m = c.depth_max;
  sensor.threads = 1;
  Renderer renderer(sensor);
  const int total = g_room->frames();
  const int n = std::min(c.frames, total);
  d.name = "synthetic room (Kinect noise model)";
  const rgbdflow::PinholeCamera& cam = sensor.depth_camera;
  d.K = {cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy};
  for (int k = 0; k < n; ++k) {
    const int i = static_cast<int>(static_cast<long long>(k) * total / n);
    const auto T = g_room->T_world_camera(i);
    RenderedFrame f = renderer.render(g_room->scene_at(i), T, static_cast<std::uint64_t>(i));
    if (f.color.size() != f.depth.size()) return false;  // this benchmark uses registered colour
    d.depth.push_back(f.depth);
    d.bgr.push_back(f.color);
    d.T_world_camera.push_back(T);
  }
  d.truth = &g_room->static_scene();
  d.truth_samples =
      sample_visible_surface(*d.truth, cam, d.T_world_camera, 0.02, sensor.depth_min_m, c.depth_max, 2);
  return true;
}

bool load_kitchen(Dataset& d, const Config& c) {
  rgbdflow::io::TumReader reader;
  rgbdflow::io::TumOptions o;
  o.depth_max_m = c.depth_max;
  const std::string dir = c.data + "/kitchen-50";
  if (!reader.open(dir, o)) return false;
  d.name = "kitchen-50 (7-Scenes, real Kinect)";
  for (std::size_t i = 0; i < reader.size(); ++i) {
    auto r = reader.load(i);
    if (!r || !r.frame.T_world_camera_gt) return false;
    const auto& k = r.frame.depth_camera;
    d.K = {k.width, k.height, k.fx, k.fy, k.cx, k.cy};
    cv::Mat color = r.frame.color;
    if (color.size() != r.frame.depth.size()) return false;
    d.depth.push_back(r.frame.depth);
    d.bgr.push_back(color);
    d.T_world_camera.push_back(*r.frame.T_world_camera_gt);
  }
  return !d.depth.empty();
}

void print_row(const char* name, double ours, double o3d, const char* fmt = "%14.2f", bool ratio = true) {
  std::printf("  %-34s", name);
  std::printf(fmt, ours);
  std::printf("  ");
  std::printf(fmt, o3d);
  if (ratio && ours != 0)
    std::printf("  %10.2fx\n", o3d / ours);
  else
    std::printf("\n");
}

void run_dataset(Dataset& d, const Config& c) {
  prepare_open3d(d);
  const std::string tmp = "/tmp/vdb_bench_" + std::to_string(getpid());
  const Result ours = in_child([&] { return run_ours(d, c, tmp + "_ours.bin"); });
  const Result o3d = in_child([&] { return run_open3d(d, c, tmp + "_o3d.bin"); });
  std::printf("\n== %s: %zu frames %dx%d, voxel %.3f m, truncation %.3f m, depth <= %.1f m, colour on\n",
              d.name.c_str(), d.depth.size(), d.K.width, d.K.height, c.voxel, c.trunc, c.depth_max);
  if (!ours.ok || !o3d.ok) {
    std::printf("  a child failed (ours ok=%d, open3d ok=%d)\n", ours.ok, o3d.ok);
    return;
  }
  std::printf("  %-34s%14s  %14s  %11s\n", "", "rgbdflow vdb", "Open3D Scalable", "Open3D/ours");
  print_row("integrate ms/frame (mean)", ours.ms_mean, o3d.ms_mean);
  print_row("integrate ms/frame (median)", ours.ms_median, o3d.ms_median);
  print_row("integrate ms/frame (max)", ours.ms_max, o3d.ms_max);
  std::printf("  %-34s%8.2f + %.2f (allocate + update)\n", "  ours: mean split ms", ours.alloc_ms,
              ours.update_ms);
  print_row("peak RSS of child, MB (ru_maxrss)", ours.maxrss_mb, o3d.maxrss_mb);
  print_row("integration memory, MB (HWM-RSS0)", ours.hwm_after_integration_mb - ours.rss_before_mb,
            o3d.hwm_after_integration_mb - o3d.rss_before_mb);
  print_row("active voxels (weight > 0)", static_cast<double>(ours.active_voxels),
            static_cast<double>(o3d.active_voxels), "%14.0f");
  print_row("blocks (8^3 leaves / 16^3 units)", static_cast<double>(ours.blocks),
            static_cast<double>(o3d.blocks), "%14.0f", false);
  print_row("mesh extraction ms", ours.mesh_ms, o3d.mesh_ms);
  print_row("mesh triangles", static_cast<double>(ours.triangles), static_cast<double>(o3d.triangles),
            "%14.0f");

  std::vector<Eigen::Vector3f> v1, v2;
  std::vector<Eigen::Vector3i> t1, t2;
  read_mesh(tmp + "_ours.bin", v1, t1);
  read_mesh(tmp + "_o3d.bin", v2, t2);
  std::remove((tmp + "_ours.bin").c_str());
  std::remove((tmp + "_o3d.bin").c_str());
  if (d.truth) {
    const Accuracy a1 = against_truth(d, v1, t1, c.voxel), a2 = against_truth(d, v2, t2, c.voxel);
    std::printf("  vs exact surfaces (%zu visible truth samples, 2 cm grid; distances capped at 5 cm):\n",
                d.truth_samples.size());
    print_row("accuracy mm (mesh vertex -> truth)", 1e3 * a1.acc, 1e3 * a2.acc);
    print_row("completeness mm (truth -> mesh)", 1e3 * a1.comp, 1e3 * a2.comp);
    print_row("Chamfer mm (mean of both)", 1e3 * a1.chamfer, 1e3 * a2.chamfer);
    print_row("recall: truth within 1 voxel, %", 100 * a1.recall, 100 * a2.recall, "%14.1f", false);
  } else {
    const MeshDistance to_o3d(v2, t2, 0.05), to_ours(v1, t1, 0.05);
    const double a = mean_distance(v1, to_o3d), b = mean_distance(v2, to_ours);
    std::printf("  Chamfer between the two meshes (point -> triangle, capped at 5 cm):\n");
    std::printf("    ours -> Open3D %.2f mm, Open3D -> ours %.2f mm, Chamfer (mean) %.2f mm\n", 1e3 * a,
                1e3 * b, 0.5 * 1e3 * (a + b));
  }
}

}  // namespace

int main(int argc, char** argv) {
  Config c;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--frames")
      c.frames = std::atoi(v.c_str());
    else if (k == "--voxel")
      c.voxel = std::atof(v.c_str());
    else if (k == "--trunc")
      c.trunc = std::atof(v.c_str());
    else if (k == "--depth-max")
      c.depth_max = std::atof(v.c_str());
    else if (k == "--data")
      c.data = v;
    else if (k == "--only")
      c.only = v;
    else if (k == "--threads")
      c.threads = std::atoi(v.c_str());
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (const char* env = std::getenv("RGBDFLOW_TEST_DATA"); env && c.data == "/work/shared/data") c.data = env;
  if (c.threads > 0) {
    // Open3D parallelises with OpenMP, which reads OMP_NUM_THREADS once at start-up:
    // set it and start again.
    const std::string want = std::to_string(c.threads);
    const char* have = std::getenv("OMP_NUM_THREADS");
    if (!have || want != have) {
      setenv("OMP_NUM_THREADS", want.c_str(), 1);
      execv("/proc/self/exe", argv);
      std::perror("execv");
      return 1;
    }
  }
  cv::setNumThreads(0);  // no OpenCV worker threads in the parent before fork()
  std::printf("vdb_bench: %ld hardware threads, using %s; each method runs alone in a forked child\n",
              sysconf(_SC_NPROCESSORS_ONLN), c.threads > 0 ? std::to_string(c.threads).c_str() : "all");
  if (c.only.empty() || c.only == "room") {
    Dataset room;
    if (load_room(room, c))
      run_dataset(room, c);
    else
      std::printf("synthetic room: colour and depth cameras differ in size; skipped\n");
  }
  if (c.only.empty() || c.only == "kitchen") {
    Dataset kitchen;
    if (load_kitchen(kitchen, c))
      run_dataset(kitchen, c);
    else
      std::printf("\nkitchen-50 not found under %s: skipped\n", c.data.c_str());
  }
  return 0;
}
