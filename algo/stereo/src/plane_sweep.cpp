// Two-view plane-sweep stereo (see plane_sweep.hpp for the method and its equations).
#include "rgbdflow/stereo/plane_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace rgbdflow::stereo {

double needed_baseline_m(const SweepOptions& o, double fx_px) {
  // sigma_z = z^2 sigma_px / (f b) <= r z  =>  b >= z sigma_px / (f r)        // Eq. (3)
  return o.max_depth_m * o.match_sigma_px / (fx_px * o.max_rel_sigma);
}

namespace {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

/// Grey CV_32FC1 at the given size (INTER_AREA: no aliasing of the fine texture).
cv::Mat grey_at(const cv::Mat& image, int width, int height, cv::Mat* color_out) {
  cv::Mat small;
  if (image.cols == width && image.rows == height)
    small = image;
  else
    cv::resize(image, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  if (color_out) *color_out = small.clone();
  cv::Mat grey;
  if (small.channels() == 3)
    cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
  else
    grey = small;
  cv::Mat f;
  grey.convertTo(f, CV_32F);
  return f;
}

enum Code : std::uint8_t { kOk = 0, kLowTexture = 1, kAmbiguous = 2, kSensor = 3 };

/// CV_8UC1 at the working camera: 255 where the view's sensor depth measured the pixel
/// or one of its 8 neighbours (forward projection of every sensor pixel), else 0.
/// Empty without sensor depth.
cv::Mat sensor_mask(const View& view, const PinholeCamera& work, const SweepOptions& o) {
  if (!o.skip_sensor_pixels || view.sensor_depth.empty()) return {};
  if (view.sensor_depth.type() != CV_32FC1 || view.sensor_depth.cols != view.sensor_camera.width ||
      view.sensor_depth.rows != view.sensor_camera.height)
    throw std::invalid_argument("plane_sweep: sensor_depth must be CV_32FC1 of sensor_camera's size");
  cv::Mat m = cv::Mat::zeros(work.height, work.width, CV_8U);
  const PinholeCamera& s = view.sensor_camera;
  const Eigen::Matrix3d R = view.T_camera_sensor.linear();
  const Eigen::Vector3d t = view.T_camera_sensor.translation();
  for (int v = 0; v < s.height; ++v) {
    const float* d = view.sensor_depth.ptr<float>(v);
    for (int u = 0; u < s.width; ++u) {
      const double z = d[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = R * Eigen::Vector3d((u - s.cx) / s.fx * z, (v - s.cy) / s.fy * z, z) + t;
      if (p.z() <= 1e-6) continue;
      const int x = static_cast<int>(std::lround(work.fx * p.x() / p.z() + work.cx));
      const int y = static_cast<int>(std::lround(work.fy * p.y() / p.z() + work.cy));
      if (x >= 0 && y >= 0 && x < work.width && y < work.height) m.at<std::uint8_t>(y, x) = 255;
    }
  }
  cv::dilate(m, m, cv::Mat::ones(3, 3, CV_8U));
  return m;
}

/// Result of one sweep through the planes of the reference view.
struct SweepMaps {
  cv::Mat inv_z;    ///< CV_32FC1 [1/m], 0 where code != kOk
  cv::Mat zncc;     ///< CV_32FC1 best ZNCC
  cv::Mat margin;   ///< CV_32FC1 second-best local minimum minus best cost
  cv::Mat texture;  ///< CV_32FC1 window std-dev [grey levels]
  cv::Mat code;     ///< CV_8UC1 Code
  int planes = 0;
};

Eigen::Vector2d project(const Eigen::Matrix3d& K, const Eigen::Vector3d& p) {
  return {K(0, 0) * p.x() / p.z() + K(0, 2), K(1, 1) * p.y() / p.z() + K(1, 2)};
}

/// Number of planes: the largest image motion between min and max depth over a grid of
/// reference pixels, divided by step_px.
int plane_count(const PinholeCamera& cr, const PinholeCamera& cs, const Eigen::Isometry3d& T_src_ref,
                const SweepOptions& o) {
  const Eigen::Matrix3d Kr_inv = cr.K().inverse(), Ks = cs.K();
  double max_motion = 0;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) {
      const Eigen::Vector3d ray =
          Kr_inv * Eigen::Vector3d((cr.width - 1) * i / 8.0, (cr.height - 1) * j / 8.0, 1);
      const Eigen::Vector3d a = T_src_ref * (ray * o.min_depth_m);
      // the farthest plane: at max_depth_m, or at infinity (the ray's direction only)
      const Eigen::Vector3d b =
          o.sweep_to_infinity ? Eigen::Vector3d(T_src_ref.linear() * ray) : T_src_ref * (ray * o.max_depth_m);
      if (a.z() <= 1e-3 || b.z() <= 1e-3) continue;
      max_motion = std::max(max_motion, (project(Ks, a) - project(Ks, b)).norm());
    }
  const int n = static_cast<int>(std::ceil(max_motion / std::max(o.step_px, 1e-3))) + 1;
  return std::clamp(n, 8, std::max(8, o.max_planes));
}

SweepMaps sweep(const cv::Mat& I, const PinholeCamera& cr, const cv::Mat& J, const PinholeCamera& cs,
                const Eigen::Isometry3d& T_src_ref, const SweepOptions& o, const cv::Mat& sensor) {
  const int W = I.cols, H = I.rows;
  const std::size_t P = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  const cv::Size win(o.window_px, o.window_px);
  cv::Mat muI, muI2;
  cv::boxFilter(I, muI, CV_32F, win);
  cv::boxFilter(I.mul(I), muI2, CV_32F, win);
  const cv::Mat varI = muI2 - muI.mul(muI);

  SweepMaps out;
  out.planes = plane_count(cr, cs, T_src_ref, o);
  const int n = out.planes;
  const double inv_min = o.sweep_to_infinity ? 0.0 : 1.0 / o.max_depth_m, inv_max = 1.0 / o.min_depth_m;
  const double d_inv = (inv_max - inv_min) / (n - 1);

  // Eq. (1): H_k x = A x + (1 / z_k) b with A = K_src R K_ref^-1, b = K_src t (the third
  // component of K_ref^-1 x is 1): A x per pixel once, then two multiply-adds per plane.
  const Eigen::Matrix3f A = (cs.K() * T_src_ref.linear() * cr.K().inverse()).cast<float>();
  const Eigen::Vector3f b = (cs.K() * T_src_ref.translation()).cast<float>();
  // want: pixels to match (not measured by the sensor); need: pixels inside a window
  // around a wanted one (their warped values feed its ZNCC)
  cv::Mat want(H, W, CV_8U, cv::Scalar(255)), need = want;
  if (!sensor.empty()) {
    cv::bitwise_not(sensor, want);
    cv::dilate(want, need, cv::Mat::ones(o.window_px, o.window_px, CV_8U));
  }
  std::vector<Eigen::Vector3f> Ax(P);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      Ax[static_cast<std::size_t>(v) * W + u] =
          A * Eigen::Vector3f(static_cast<float>(u), static_cast<float>(v), 1);
  // A window whose centre maps closer than half a window to the other image's border is
  // not compared (cost 2).
  const float margin = 0.5f * static_cast<float>(o.window_px);
  const float u_hi = static_cast<float>(J.cols - 1) - margin, v_hi = static_cast<float>(J.rows - 1) - margin;

  // Per pixel, tracked plane by plane (no cost volume): the two lowest local minima of
  // the cost curve (padded with 2 at both ends), the neighbours of the lowest.
  std::vector<float> c1(P, 2.0f), c2(P, 2.0f);  // cost at k - 1, k - 2
  std::vector<float> best(P, 3.0f), best_l(P, 2.0f), best_r(P, 2.0f), second(P, 3.0f);
  std::vector<std::int16_t> best_k(P, -1);
  std::vector<std::uint8_t> inside(P);
  cv::Mat stack(H, W, CV_32FC3), box;  // per pixel: J o H, (J o H)^2, I (J o H)
  auto take_minimum = [&](std::size_t p, int k, float left, float c, float right) {
    if (!(c <= left && c <= right)) return;
    if (c < best[p]) {
      second[p] = best[p];
      best[p] = c;
      best_k[p] = static_cast<std::int16_t>(k);
      best_l[p] = left;
      best_r[p] = right;
    } else if (c < second[p]) {
      second[p] = c;
    }
  };
  for (int k = 0; k < n; ++k) {
    const float s = static_cast<float>(inv_min + k * d_inv);
    const Eigen::Vector3f sb = s * b;
    for (int v = 0; v < H; ++v) {
      const float* iv = I.ptr<float>(v);
      const std::uint8_t* nd = need.ptr<std::uint8_t>(v);
      float* st = stack.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        const std::size_t p = static_cast<std::size_t>(v) * W + u;
        const Eigen::Vector3f x = Ax[p] + sb;
        float w = 0.0f;
        inside[p] = 0;
        if (nd[u] && x.z() > 1e-6f) {
          const float us = x.x() / x.z(), vs = x.y() / x.z();
          if (us >= margin && vs >= margin && us <= u_hi && vs <= v_hi) {
            const int u0 = static_cast<int>(us), v0 = static_cast<int>(vs);
            const float fu = us - static_cast<float>(u0), fv = vs - static_cast<float>(v0);
            const float* r0 = J.ptr<float>(v0) + u0;
            const float* r1 = J.ptr<float>(v0 + 1) + u0;
            w = (1 - fv) * ((1 - fu) * r0[0] + fu * r0[1]) + fv * ((1 - fu) * r1[0] + fu * r1[1]);
            inside[p] = 1;
          }
        }
        st[3 * u] = w;
        st[3 * u + 1] = w * w;
        st[3 * u + 2] = iv[u] * w;
      }
    }
    cv::boxFilter(stack, box, CV_32F, win);
    for (int v = 0; v < H; ++v) {
      const float* mi = muI.ptr<float>(v);
      const float* vi = varI.ptr<float>(v);
      const float* bx = box.ptr<float>(v);
      const std::uint8_t* wt = want.ptr<std::uint8_t>(v);
      for (int u = 0; u < W; ++u) {
        const std::size_t p = static_cast<std::size_t>(v) * W + u;
        if (!wt[u]) continue;
        float c = 2.0f;
        if (inside[p]) {
          const float mj = bx[3 * u], vj = bx[3 * u + 1] - mj * mj, cov = bx[3 * u + 2] - mi[u] * mj;
          const float den = vi[u] * vj;
          c = 1.0f - (den > 1e-6f ? cov / std::sqrt(den) : 0.0f);  // Eq. (2)
        }
        if (k > 0) take_minimum(p, k - 1, k > 1 ? c2[p] : 2.0f, c1[p], c);
        c2[p] = c1[p];
        c1[p] = c;
      }
    }
  }
  for (std::size_t p = 0; p < P; ++p) take_minimum(p, n - 1, n > 1 ? c2[p] : 2.0f, c1[p], 2.0f);

  out.inv_z = cv::Mat::zeros(H, W, CV_32F);
  out.zncc = cv::Mat::zeros(H, W, CV_32F);
  out.margin = cv::Mat::zeros(H, W, CV_32F);
  out.texture = cv::Mat::zeros(H, W, CV_32F);
  out.code = cv::Mat(H, W, CV_8U, cv::Scalar(kAmbiguous));
  const float min_var = static_cast<float>(o.min_texture * o.min_texture);
  for (int v = 0; v < H; ++v) {
    const float* vi = varI.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * W + u;
      if (!want.at<std::uint8_t>(v, u)) {
        out.code.at<std::uint8_t>(v, u) = kSensor;
        continue;
      }
      out.texture.at<float>(v, u) = std::sqrt(std::max(vi[u], 0.0f));
      if (!(vi[u] >= min_var)) {
        out.code.at<std::uint8_t>(v, u) = kLowTexture;
        continue;
      }
      const int kb = best_k[p];
      const float cb = best[p], sec = std::min(second[p], 2.0f);
      out.zncc.at<float>(v, u) = 1.0f - cb;
      out.margin.at<float>(v, u) = sec - cb;
      // border windows (reflected by the box filter) and windows whose neighbouring planes
      // leave the other image are not trusted
      const int rad = o.window_px / 2;
      if (u < rad || v < rad || u >= W - rad || v >= H - rad) continue;
      if (kb <= 0 || kb >= n - 1 || 1.0f - cb < o.min_zncc || sec - cb < o.uniqueness || best_l[p] >= 2.0f ||
          best_r[p] >= 2.0f)
        continue;
      const float den = best_l[p] - 2.0f * cb + best_r[p];
      const float delta = den > 1e-9f ? std::clamp(0.5f * (best_l[p] - best_r[p]) / den, -0.5f, 0.5f) : 0.0f;
      out.inv_z.at<float>(v, u) = static_cast<float>(inv_min + (kb + delta) * d_inv);
      out.code.at<std::uint8_t>(v, u) = kOk;
    }
  }
  return out;
}

}  // namespace

SweepResult plane_sweep(const View& ref, const View& src, const SweepOptions& o) {
  if (ref.image.empty() || src.image.empty()) throw std::invalid_argument("plane_sweep: empty image");
  if (ref.image.depth() != CV_8U || src.image.depth() != CV_8U)
    throw std::invalid_argument("plane_sweep: images must be 8-bit (BGR or grey)");
  if (!(o.min_depth_m > 0) || !(o.max_depth_m > o.min_depth_m) || o.window_px < 3 || o.window_px % 2 == 0 ||
      !(o.scale > 0) || !(o.max_rel_sigma > 0) || !(o.match_sigma_px > 0))
    throw std::invalid_argument("plane_sweep: bad options");
  const double t0 = thread_cpu_ms();
  SweepResult res;
  const Eigen::Isometry3d T_src_ref = src.T_world_camera.inverse() * ref.T_world_camera;
  res.baseline_m = T_src_ref.translation().norm();
  const int W = std::max(8, static_cast<int>(std::lround(ref.camera.width * o.scale)));
  const int H = std::max(8, static_cast<int>(std::lround(ref.camera.height * o.scale)));
  const int Ws = std::max(8, static_cast<int>(std::lround(src.camera.width * o.scale)));
  const int Hs = std::max(8, static_cast<int>(std::lround(src.camera.height * o.scale)));
  res.camera = ref.camera.scaled(W, H);
  const PinholeCamera cs = src.camera.scaled(Ws, Hs);
  res.needed_baseline_m = needed_baseline_m(o, res.camera.fx);
  if (res.baseline_m < res.needed_baseline_m) {
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "baseline %.3f m too small: sigma_z/z <= %.1f %% at %.1f m needs >= %.3f m (%.2f px matching "
        "noise, f = %.0f px)",
        res.baseline_m, 100 * o.max_rel_sigma, o.max_depth_m, res.needed_baseline_m, o.match_sigma_px,
        res.camera.fx);
    res.status = buf;
    res.cpu_ms = thread_cpu_ms() - t0;
    return res;
  }
  const cv::Mat I = grey_at(ref.image, W, H, &res.color);
  const cv::Mat J = grey_at(src.image, Ws, Hs, nullptr);
  const SweepMaps a = sweep(I, res.camera, J, cs, T_src_ref, o, sensor_mask(ref, res.camera, o));
  SweepMaps b;
  const Eigen::Isometry3d T_ref_src = T_src_ref.inverse();
  if (o.lr_check) b = sweep(J, cs, I, res.camera, T_ref_src, o, sensor_mask(src, cs, o));
  res.planes = a.planes;

  res.depth = cv::Mat::zeros(H, W, CV_32F);
  res.sigma_m = cv::Mat::zeros(H, W, CV_32F);
  res.confidence = cv::Mat::zeros(H, W, CV_32F);
  res.pixels = static_cast<std::int64_t>(W) * H;
  const Eigen::Matrix3d Kr = res.camera.K(), Kr_inv = Kr.inverse(), Ks = cs.K(), Ks_inv = Ks.inverse();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::uint8_t code = a.code.at<std::uint8_t>(v, u);
      if (code == kSensor) {
        ++res.sensor_covered;
        continue;
      }
      if (code == kLowTexture) {
        ++res.low_texture;
        continue;
      }
      if (code != kOk) {
        ++res.ambiguous;
        continue;
      }
      const double z = 1.0 / a.inv_z.at<float>(v, u);
      if (z > o.max_depth_m) {
        ++res.beyond;
        continue;
      }
      const Eigen::Vector3d ray = Kr_inv * Eigen::Vector3d(u, v, 1);
      const Eigen::Vector3d Xs = T_src_ref * (ray * z);
      if (Xs.z() <= 1e-3) {
        ++res.ambiguous;
        continue;
      }
      const Eigen::Vector2d q = project(Ks, Xs);
      if (o.lr_check) {
        const int qu = static_cast<int>(std::lround(q.x())), qv = static_cast<int>(std::lround(q.y()));
        bool ok = qu >= 0 && qv >= 0 && qu < Ws && qv < Hs && b.code.at<std::uint8_t>(qv, qu) == kOk;
        if (ok) {
          const double zs = 1.0 / b.inv_z.at<float>(qv, qu);
          const Eigen::Vector3d back = T_ref_src * ((Ks_inv * Eigen::Vector3d(qu, qv, 1)) * zs);
          ok = back.z() > 1e-3 && (project(Kr, back) - Eigen::Vector2d(u, v)).norm() <= o.lr_max_px;
        }
        if (!ok) {
          ++res.inconsistent;
          continue;
        }
      }
      // Eq. (3): image motion in the other view per metre of depth
      const double dz = 1e-3 * z;
      const double motion = (project(Ks, T_src_ref * (ray * (z + dz))) - q).norm() / dz;
      const double sigma = o.match_sigma_px / std::max(motion, 1e-12);
      if (sigma > o.max_rel_sigma * z) {
        ++res.uncertain;
        continue;
      }
      res.depth.at<float>(v, u) = static_cast<float>(z);
      res.sigma_m.at<float>(v, u) = static_cast<float>(sigma);
      const float zn = a.zncc.at<float>(v, u);
      const float un = std::min(1.0f, a.margin.at<float>(v, u) / static_cast<float>(2 * o.uniqueness));
      const float tx = std::min(1.0f, a.texture.at<float>(v, u) / static_cast<float>(2 * o.min_texture));
      res.confidence.at<float>(v, u) = std::clamp(zn * un * tx, 1e-3f, 1.0f);
      ++res.valid_pixels;
    }
  res.ok = true;
  res.status = "ok";
  res.cpu_ms = thread_cpu_ms() - t0;
  return res;
}

}  // namespace rgbdflow::stereo
