// Projective point-to-plane ICP: pyramid construction and the Gauss-Newton loop.
#include "rgbdflow/depth_tracking/projective_icp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "rgbdflow/types/depth_noise.hpp"

namespace rgbdflow::mapping {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The camera of the next coarser level (2x2 blocks; pixel centres stay at integers).
PinholeCamera half_resolution(const PinholeCamera& k) {
  return {
      k.width / 2, k.height / 2, k.fx * 0.5, k.fy * 0.5, (k.cx + 0.5) * 0.5 - 0.5, (k.cy + 0.5) * 0.5 - 0.5};
}

// 2x2 block average of the depths that agree with the block's first valid depth.
void downsample_depth(const cv::Mat& d, double step_rel, cv::Mat& out) {
  out.create(d.rows / 2, d.cols / 2, CV_32F);
  for (int v = 0; v < out.rows; ++v) {
    const float* r0 = d.ptr<float>(2 * v);
    const float* r1 = d.ptr<float>(2 * v + 1);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) {
      const float z[4] = {r0[2 * u], r0[2 * u + 1], r1[2 * u], r1[2 * u + 1]};
      float ref = 0;
      for (float x : z)
        if (x > 0) {
          ref = x;
          break;
        }
      float sum = 0;
      int n = 0;
      for (float x : z)
        if (x > 0 && std::abs(x - ref) <= step_rel * ref) {
          sum += x;
          ++n;
        }
      o[u] = n ? sum / static_cast<float>(n) : 0.f;
    }
  }
}

// Fills L in place: its buffers are reused from frame to frame (fresh multi-megabyte
// allocations cost more in page faults than the computation itself).
// Every element of the vertex and normal buffers is written (NaN where there is none), so
// they are sized, not filled, first. Without normals the caller writes every normal.
void make_level(const cv::Mat& d, const PinholeCamera& k, double step_rel, bool with_normals, DepthLevel& L) {
  L.camera = k;
  L.valid = 0;
  const int w = d.cols, h = d.rows;
  const Eigen::Vector3f none = Eigen::Vector3f::Constant(kNaN);
  L.vertices.resize(static_cast<std::size_t>(w) * h);
  L.normals.resize(static_cast<std::size_t>(w) * h);
  const float ifx = static_cast<float>(1.0 / k.fx), ify = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  for (int v = 0; v < h; ++v) {
    const float* row = d.ptr<float>(v);
    Eigen::Vector3f* out = &L.vertices[static_cast<std::size_t>(v) * w];
    for (int u = 0; u < w; ++u) {
      const float z = row[u];
      if (z > 0)
        out[u] = {(static_cast<float>(u) - cx) * z * ifx, (static_cast<float>(v) - cy) * z * ify,
                  z};  // eq. 1
      else
        out[u] = none;
    }
  }
  if (!with_normals) return;
  const float step = static_cast<float>(step_rel);
  for (int v = 0; v < h; ++v) {
    Eigen::Vector3f* out = &L.normals[static_cast<std::size_t>(v) * w];
    if (v == 0 || v + 1 == h) {
      std::fill(out, out + w, none);
      continue;
    }
    out[0] = none;
    if (w > 1) out[w - 1] = none;
    for (int u = 1; u + 1 < w; ++u) {
      out[u] = none;
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const Eigen::Vector3f& c = L.vertices[i];
      const Eigen::Vector3f& l = L.vertices[i - 1];
      const Eigen::Vector3f& r = L.vertices[i + 1];
      const Eigen::Vector3f& t = L.vertices[i - w];
      const Eigen::Vector3f& b = L.vertices[i + w];
      const float z = c.z();
      if (!(z > 0) || !(l.z() > 0) || !(r.z() > 0) || !(t.z() > 0) || !(b.z() > 0)) continue;
      const float lim = step * z;
      if (std::abs(l.z() - z) > lim || std::abs(r.z() - z) > lim || std::abs(t.z() - z) > lim ||
          std::abs(b.z() - z) > lim)
        continue;
      Eigen::Vector3f n = (r - l).cross(b - t);
      const float len = n.norm();
      if (!(len > 0)) continue;
      n /= len;
      if (n.dot(c) > 0) n = -n;  // towards the camera
      out[u] = n;
      ++L.valid;
    }
  }
}

Eigen::Isometry3d se3_exp(const Eigen::Matrix<double, 6, 1>& xi) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  if (angle > 0) t.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  t.translation() = xi.tail<3>();
  return t;
}

/// Four floats in one SSE register (GCC / Clang vector extension).
using F4 = float __attribute__((vector_size(16)));

struct Normal6 {
  double h[21] = {};  // upper triangle of J^T W J, row-major
  double b[6] = {};
  double cost = 0;
  int n = 0;
  int considered = 0;
};

/// Axial depth noise variance relative to the noise at 1 m (IcpOptions::noise_weighting).
struct NoiseModel {
  bool on = false;
  float inv_var1 = 1;  ///< 1 / sigma(1 m)^2
  explicit NoiseModel(bool weighting) : on(weighting) {
    const float s1 = structured_light_sigma_m(1.f);
    inv_var1 = 1.f / (s1 * s1);
  }
  /// (sigma(z_a)^2 + sigma(z_b)^2) / (2 sigma(1 m)^2)
  [[nodiscard]] float relative_variance(float za, float zb) const {
    const float sa = structured_light_sigma_m(za), sb = structured_light_sigma_m(zb);
    return 0.5f * (sa * sa + sb * sb) * inv_var1;
  }
};

// One association + accumulation pass over the source pixels (eqs. 1-2 and the
// linearised point-to-plane residual r = n_ref . (T p - q)).
void accumulate(const DepthLevel& src, const DepthLevel& dst, const Eigen::Isometry3d& T, int stride,
                float max_dist, float min_cos, RobustKernel kernel, float kernel_m, const NoiseModel& noise,
                Normal6& acc) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const auto& k = dst.camera;
  const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  const int w = src.camera.width, h = src.camera.height;
  const int dw = k.width, dh = k.height;
  const float max_d2 = max_dist * max_dist;
  double noise_weight_sum = 0;
  for (int v = 0; v < h; v += stride) {
    // Per-row sums in float (a few hundred terms), then into the double totals. J^T W J
    // row by row in 4-wide vectors (all 36 products: the lower triangle is not used),
    // each element summed in the same order as a scalar loop would.
    F4 rh[6][2] = {}, rb[2] = {};
    float rcost = 0;
    int rn = 0, rconsidered = 0;
    for (int u = 0; u < w; u += stride) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const Eigen::Vector3f& ns = src.normals[i];
      if (!(ns.x() == ns.x())) continue;
      ++rconsidered;
      const Eigen::Vector3f q = R * src.vertices[i] + t;  // eq. 2
      if (!(q.z() > 0)) continue;
      const float iz = 1.f / q.z();
      const float fu = fx * q.x() * iz + cx + 0.5f, fv = fy * q.y() * iz + cy + 0.5f;  // nearest pixel
      if (!(fu >= 0.f && fv >= 0.f && fu < static_cast<float>(dw) && fv < static_cast<float>(dh))) continue;
      const int pu = static_cast<int>(fu), pv = static_cast<int>(fv);
      const std::size_t j = static_cast<std::size_t>(pv) * dw + pu;
      const Eigen::Vector3f& nd = dst.normals[j];
      if (!(nd.x() == nd.x())) continue;
      const Eigen::Vector3f diff = q - dst.vertices[j];
      if (diff.squaredNorm() > max_d2) continue;
      if ((R * ns).dot(nd) < min_cos) continue;
      const float r = nd.dot(diff);
      // The kernel on the residual in units of the noise at 1 m, the weight over its variance.
      const float var = noise.on ? noise.relative_variance(src.vertices[i].z(), dst.vertices[j].z()) : 1.f;
      const float rs = noise.on ? r / std::sqrt(var) : r;
      float wgt = 1.f;
      const float ar = std::abs(rs);
      if (kernel == RobustKernel::kHuber) {
        if (ar > kernel_m) wgt = kernel_m / ar;
      } else if (kernel == RobustKernel::kTukey) {
        if (ar >= kernel_m) continue;
        const float x = 1.f - (rs / kernel_m) * (rs / kernel_m);
        wgt = x * x;
      }
      if (noise.on) {
        wgt /= var;
        noise_weight_sum += 1.0 / var;
      }
      const Eigen::Vector3f a = q.cross(nd);
      const float J[6] = {a.x(), a.y(), a.z(), nd.x(), nd.y(), nd.z()};
      const F4 lo = {J[0], J[1], J[2], J[3]}, hi = {J[4], J[5], 0.f, 0.f};
      const float wr = wgt * r;
      for (int p = 0; p < 6; ++p) {
        const float wj = wgt * J[p];
        rh[p][0] += wj * lo;
        rh[p][1] += wj * hi;
      }
      rb[0] += wr * lo;
      rb[1] += wr * hi;
      rcost += wr * r;
      ++rn;
    }
    int m = 0;
    for (int p = 0; p < 6; ++p) {
      for (int s = p; s < 6; ++s) acc.h[m++] += rh[p][s / 4][s % 4];
      acc.b[p] += rb[p / 4][p % 4];
    }
    acc.cost += rcost;
    acc.n += rn;
    acc.considered += rconsidered;
  }
  if (noise.on && noise_weight_sum > 0) {  // weights of mean one: the information of acc.n points
    const double scale = acc.n / noise_weight_sum;
    for (double& x : acc.h) x *= scale;
    for (double& x : acc.b) x *= scale;
    acc.cost *= scale;
  }
}

}  // namespace

DepthPyramid build_pyramid(const cv::Mat& depth_m, const PinholeCamera& camera, const IcpOptions& o) {
  DepthPyramid p;
  build_pyramid(depth_m, camera, o, p);
  return p;
}

void build_pyramid(const cv::Mat& depth_m, const PinholeCamera& camera, const IcpOptions& o,
                   DepthPyramid& p) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1)
    throw std::invalid_argument("build_pyramid: depth must be a non-empty CV_32FC1 image in metres");
  if (depth_m.cols != camera.width || depth_m.rows != camera.height)
    throw std::invalid_argument("build_pyramid: depth size differs from the camera");
  if (o.levels < 1 || o.levels > 8) throw std::invalid_argument("build_pyramid: levels must be in [1, 8]");
  p.levels.resize(static_cast<std::size_t>(o.levels));
  p.depth.resize(static_cast<std::size_t>(o.levels));
  cv::Mat& d0 = p.depth[0];
  d0.create(depth_m.rows, depth_m.cols, CV_32F);
  const float lo = static_cast<float>(o.min_depth_m), hi = static_cast<float>(o.max_depth_m);
  for (int v = 0; v < d0.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* row = d0.ptr<float>(v);
    for (int u = 0; u < d0.cols; ++u) row[u] = in[u] >= lo && in[u] <= hi ? in[u] : 0.f;
  }
  PinholeCamera k = camera;
  for (int l = 0; l < o.levels; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    if (l > 0) {
      downsample_depth(p.depth[ul - 1], o.max_depth_step_rel, p.depth[ul]);
      k = half_resolution(k);
    }
    const bool coarse_normals = l == 0 && o.levels > 1 && o.fine_normals_from_coarse;
    make_level(p.depth[ul], k, o.max_depth_step_rel, !coarse_normals, p.levels[ul]);
  }
  if (o.levels > 1 && o.fine_normals_from_coarse) {
    // Full-resolution normals from the 2x2-averaged level: less noisy than central
    // differences of raw depth, and not computed twice. The depth test keeps a normal
    // from crossing an edge.
    DepthLevel& f = p.levels[0];
    const DepthLevel& c = p.levels[1];
    const int w = f.camera.width, h = f.camera.height, cw = c.camera.width, ch = c.camera.height;
    const float step = static_cast<float>(2.0 * o.max_depth_step_rel);
    for (int v = 0; v < h; ++v) {
      const int cv = std::min(v / 2, ch - 1);
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        f.normals[i] = Eigen::Vector3f::Constant(kNaN);
        const float z = f.vertices[i].z();
        if (!(z > 0)) continue;
        const std::size_t j = static_cast<std::size_t>(cv) * cw + std::min(u / 2, cw - 1);
        const Eigen::Vector3f& n = c.normals[j];
        if (!(n.x() == n.x()) || std::abs(c.vertices[j].z() - z) > step * z) continue;
        f.normals[i] = n;
        ++f.valid;
      }
    }
  }
}

IcpResult align_projective(const DepthPyramid& cur, const DepthPyramid& ref, const Eigen::Isometry3d& guess,
                           const IcpOptions& o, int source_offset) {
  if (source_offset < 0 || cur.empty() ||
      cur.levels.size() != ref.levels.size() + static_cast<std::size_t>(source_offset))
    throw std::invalid_argument("align_projective: pyramids differ in depth or are empty");
  IcpResult res;
  Eigen::Isometry3d T = guess;
  const int levels = static_cast<int>(cur.levels.size());
  const int finest = source_offset;
  const NoiseModel noise(o.noise_weighting);
  Normal6 last;
  Eigen::Matrix<double, 6, 6> last_h;
  bool have_h = false;
  for (int l = levels - 1; l >= finest; --l) {
    const int iters =
        l < static_cast<int>(o.iterations.size()) ? o.iterations[static_cast<std::size_t>(l)] : 5;
    const int stride = l == 0 ? std::max(1, o.finest_stride) : 1;
    const float max_dist = static_cast<float>(o.max_distance_m * std::ldexp(1.0, l));
    for (int it = 0; it < iters; ++it) {
      Normal6 acc;
      accumulate(cur.levels[static_cast<std::size_t>(l)], ref.levels[static_cast<std::size_t>(l - finest)], T,
                 stride, max_dist, static_cast<float>(o.min_normal_cos), o.kernel,
                 static_cast<float>(o.kernel_m), noise, acc);
      ++res.iterations;
      ++res.iterations_per_level[static_cast<std::size_t>(l)];
      if (acc.n < 6) {
        last = acc;
        break;
      }
      Eigen::Matrix<double, 6, 6> H;
      Eigen::Matrix<double, 6, 1> b;
      int m = 0;
      for (int p = 0; p < 6; ++p) {
        for (int s = p; s < 6; ++s) H(p, s) = H(s, p) = acc.h[m++];
        b[p] = acc.b[p];
      }
      Eigen::Matrix<double, 6, 1> xi = H.ldlt().solve(-b);
      if (o.weak_direction_ratio > 0) {
        // Solve in the eigenbasis of H and leave out directions the geometry does not
        // constrain (e.g. along a corridor): there the prediction is kept instead of noise.
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
        const double lmax = std::max(eig.eigenvalues()[5], 1e-300);
        xi.setZero();
        for (int e = 0; e < 6; ++e) {
          const double lambda = eig.eigenvalues()[e];
          if (lambda < o.weak_direction_ratio * lmax) continue;
          const auto vec = eig.eigenvectors().col(e);
          xi -= vec * (vec.dot(b) / lambda);
        }
      }
      if (!xi.allFinite()) {
        last = acc;
        break;
      }
      T = se3_exp(xi) * T;
      T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();  // no drift off SO(3)
      last = acc;
      if (l == finest) {
        last_h = H;
        have_h = true;
      }
      if (xi.head<3>().norm() < o.stop_rotation_rad && xi.tail<3>().norm() < o.stop_translation_m)
        break;  // early exit
    }
  }
  res.T_ref_cur = T;
  res.inliers = last.n;
  res.inlier_share = last.considered > 0 ? static_cast<double>(last.n) / last.considered : 0.0;
  res.rms_m = last.n > 0 ? std::sqrt(last.cost / last.n) : 0.0;
  if (have_h) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(last_h, Eigen::EigenvaluesOnly);
    const double cond = es.eigenvalues()[0] / std::max(es.eigenvalues()[5], 1e-300);
    res.information = last_h;
    res.condition = cond;
    if (cond < o.min_condition) {
      res.status = "degenerate geometry: the 6x6 system is ill-conditioned (" + std::to_string(cond) +
                   "), e.g. a single plane";
      return res;
    }
  }
  if (last.n < 6 || res.inlier_share < o.min_inlier_share) {
    res.status = "too few associations: " + std::to_string(last.n) + " of " +
                 std::to_string(last.considered) + " source points (" +
                 std::to_string(res.inlier_share * 100.0) + " %) — too little overlap or depth";
    return res;
  }
  res.valid = true;
  res.status = "ok";
  return res;
}

}  // namespace rgbdflow::mapping
