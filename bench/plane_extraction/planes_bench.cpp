// AHC planes (planes node) vs PCL 1.13 OrganizedMultiPlaneSegmentation on the same
// synthetic room frames (640x480, Kinect-like depth noise): frames/s on one thread
// (PCL: integral-image normals + segmentation), planes per frame, share of valid
// pixels assigned to a plane, RMS distance of the inliers to each method's own fitted
// planes and to the true faces (face of the majority of a plane's pixels).
//   usage: wta_planes_bench [frames=40]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <map>
#include <vector>

#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>

#include "planes/algo/plane_extraction.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rs = rgbdflow::synth;
namespace rp = rgbdflow::planes;
using Clock = std::chrono::steady_clock;

// CPU time of this thread [s]: on a shared machine, wall time also counts the time
// other processes held the core.
double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

namespace {

struct Stats {
  double seconds = 0;  ///< wall
  double cpu = 0;      ///< thread CPU
  double planes = 0;
  double covered = 0, valid = 0;
  double sq_own = 0, sq_true = 0, n = 0;
  double angle_sum = 0, angle_n = 0;
};

struct Frame {
  cv::Mat depth, face_ids;
  Eigen::Isometry3d T_world_camera;
  rs::Scene scene;
};

// Accumulates the RMS of one plane's pixels (label image == k) about its fit and the true face.
void account(const Frame& f, const cv::Mat& labels, int k, const Eigen::Vector3d& n, double d,
             const rgbdflow::PinholeCamera& cam, Stats& s) {
  std::map<int, int> votes;
  std::vector<Eigen::Vector3d> pts;
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u)
      if (labels.at<int>(v, u) == k) {
        const double z = f.depth.at<float>(v, u);
        pts.emplace_back((u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z);
        ++votes[f.face_ids.at<int>(v, u)];
      }
  int face = -1, best = 0;
  for (auto [id, c] : votes)
    if (c > best) face = id, best = c;
  if (face < 0) return;
  const rs::Face& fc = f.scene.faces[face];
  Eigen::Vector3d nt = f.T_world_camera.linear().transpose() * fc.normal;
  double dt = fc.normal.dot(f.T_world_camera.translation()) - fc.normal.dot(fc.center);
  for (const auto& p : pts) {
    const double e0 = n.dot(p) + d, e1 = nt.dot(p) + dt;
    s.sq_own += e0 * e0, s.sq_true += e1 * e1, s.n += 1;
  }
  if (dt < 0) nt = -nt;
  const Eigen::Vector3d nn = n.dot(nt) < 0 ? -n : n;
  s.angle_sum += std::acos(std::min(1.0, nn.dot(nt))) * 180.0 / M_PI * static_cast<double>(pts.size());
  s.angle_n += static_cast<double>(pts.size());
}

void print(const char* name, const Stats& s, int frames) {
  std::printf(
      "%-32s CPU %6.1f fps (%6.2f ms), wall %6.1f fps %5.1f planes %7.1f %% covered  RMS own %6.2f mm  true "
      "%6.2f mm  "
      "normal err %5.2f deg\n",
      name, frames / s.cpu, 1e3 * s.cpu / frames, frames / s.seconds, s.planes / frames,
      100 * s.covered / s.valid, 1e3 * std::sqrt(s.sq_own / s.n), 1e3 * std::sqrt(s.sq_true / s.n),
      s.angle_sum / s.angle_n);
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 40;
  rs::Sequence seq(rs::SequenceOptions{});
  const rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  rs::Renderer r(so);
  const rgbdflow::PinholeCamera cam = so.depth_camera;
  std::vector<Frame> fs;
  for (int k = 0; k < frames; ++k) {
    const int i = (k * seq.frames()) / frames;
    Frame f;
    f.T_world_camera = seq.T_world_camera(i);
    f.scene = seq.scene_at(i);
    f.depth = r.render(f.scene, f.T_world_camera, i).depth;
    f.depth.setTo(0, f.depth > 4.0f);
    r.exact_depth(f.scene, cam, f.T_world_camera, &f.face_ids);
    fs.push_back(f);
  }
  std::printf(
      "%d room frames, %dx%d, depth noise sigma(z) = %.4f + %.4f (z - %.1f)^2 m, 1 mm steps, 1 thread\n",
      frames, cam.width, cam.height, so.noise_c0_m, so.noise_c2, so.noise_z0_m);

  Stats ahc, ahc_ls, pcl_s;
  for (int variant = 0; variant < 2; ++variant) {
    Stats& s = variant == 0 ? ahc : ahc_ls;
    rp::ExtractOptions o;
    if (variant == 1) o.ransac_iterations = 0;
    for (const auto& f : fs) {
      const auto t0 = Clock::now();
      const double c0 = cpu_s();
      const rp::ExtractResult e = rp::extract_planes(f.depth, {cam.fx, cam.fy, cam.cx, cam.cy}, o);
      s.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      s.cpu += cpu_s() - c0;
      s.planes += static_cast<double>(e.planes.size());
      s.covered += cv::countNonZero(e.labels);
      s.valid += cv::countNonZero(f.depth > 0);
      cv::Mat lab;
      e.labels.convertTo(lab, CV_32S);
      for (std::size_t k = 0; k < e.planes.size(); ++k)
        account(f, lab, static_cast<int>(k + 1), e.planes[k].normal, e.planes[k].d, cam, s);
    }
  }

  for (const auto& f : fs) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>(cam.width, cam.height));
    cloud->is_dense = false;
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u) {
        const float z = f.depth.at<float>(v, u);
        auto& p = cloud->at(u, v);
        if (z > 0) {
          p.x = static_cast<float>((u - cam.cx) * z / cam.fx);
          p.y = static_cast<float>((v - cam.cy) * z / cam.fy);
          p.z = z;
        } else {
          p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
        }
      }
    const auto t0 = Clock::now();
    const double c0 = cpu_s();
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(10.0f);
    pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
    ne.setInputCloud(cloud);
    ne.compute(*normals);
    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    mps.setMinInliers(800);
    mps.setAngularThreshold(3.0 * M_PI / 180.0);
    mps.setDistanceThreshold(0.02);
    mps.setInputNormals(normals);
    mps.setInputCloud(cloud);
    std::vector<pcl::PlanarRegion<pcl::PointXYZ>, Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
        regions;
    std::vector<pcl::ModelCoefficients> coeffs;
    std::vector<pcl::PointIndices> inliers;
    pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
    std::vector<pcl::PointIndices> label_indices, boundary;
    mps.segmentAndRefine(regions, coeffs, inliers, labels, label_indices, boundary);
    pcl_s.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    pcl_s.cpu += cpu_s() - c0;
    pcl_s.planes += static_cast<double>(inliers.size());
    pcl_s.valid += cv::countNonZero(f.depth > 0);
    cv::Mat lab = cv::Mat::zeros(cam.height, cam.width, CV_32S);
    for (std::size_t k = 0; k < inliers.size(); ++k)
      for (int idx : inliers[k].indices)
        lab.at<int>(idx / cam.width, idx % cam.width) = static_cast<int>(k + 1);
    pcl_s.covered += cv::countNonZero(lab);
    for (std::size_t k = 0; k < inliers.size(); ++k) {
      Eigen::Vector3d n(coeffs[k].values[0], coeffs[k].values[1], coeffs[k].values[2]);
      double d = coeffs[k].values[3];
      const double nn = n.norm();
      account(f, lab, static_cast<int>(k + 1), n / nn, d / nn, cam, pcl_s);
    }
  }
  print("AHC + RANSAC/LS (planes node)", ahc, frames);
  print("AHC + LS only", ahc_ls, frames);
  print("PCL IntegralImage + OMPS refine", pcl_s, frames);
  std::printf("speed ratio AHC / PCL: %.2fx (CPU time), %.2fx (wall)\n", pcl_s.cpu / ahc.cpu,
              pcl_s.seconds / ahc.seconds);
  return 0;
}
