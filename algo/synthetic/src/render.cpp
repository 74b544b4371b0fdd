// Z-buffer rasteriser, procedural shading and sensor model of the synthetic renderer.
#include "rgbdflow/synthetic/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "texture.hpp"

namespace rgbdflow::synth {

namespace {

constexpr double kNear = 1e-3;     // near clipping plane [m]
constexpr double kEdgeEps = 1e-6;  // [px] pixels on shared edges go to both faces

/// A face transformed into one camera, with what shading needs.
struct FaceCam {
  double d = 0;  ///< plane n.X = d in the camera frame (d < 0 on the visible side)
  float nx = 0, ny = 0, nz = 0;
  float ux = 0, uy = 0, uz = 0, u0 = 0;  ///< texture u [m] = z (u . ray) + u0
  float vx = 0, vy = 0, vz = 0, v0 = 0;
  float k[3] = {0, 0, 0};          ///< base colour x shading x exposure x 255
  float albedo0 = 0, albedo1 = 0;  ///< albedo = albedo0 + albedo1 * pattern lane (1 - c, 2 c / 65280)
  float tint0 = 0, tint1 = 0;      ///< tint factor = tint0 + tint1 * colour lane
  float inv_texel = 0;             ///< 1 / texel [1/m]
  float level_k = 0;               ///< footprint^2 [texel^2] = (z |ray|)^3 level_k
  float off_u = 0, off_v = 0;      ///< pattern offset [texels], < table size
};

inline int fast_floor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

struct Poly {
  int n = 0;
  Eigen::Vector3d p[8];
};

/// Sutherland-Hodgman against z >= kNear.
Poly clip_near(const Poly& in) {
  Poly out;
  for (int i = 0; i < in.n; ++i) {
    const Eigen::Vector3d& a = in.p[i];
    const Eigen::Vector3d& b = in.p[(i + 1) % in.n];
    const bool ia = a.z() >= kNear;
    const bool ib = b.z() >= kNear;
    if (ia) out.p[out.n++] = a;
    if (ia != ib) out.p[out.n++] = a + (b - a) * ((kNear - a.z()) / (b.z() - a.z()));
  }
  return out;
}

}  // namespace

struct RenderBuffers {
  PinholeCamera cam;
  std::vector<float> xn, yn;  // normalised ray coordinates per column / row
  cv::Mat z;                  // CV_32F, +inf = nothing
  cv::Mat id;                 // CV_32S, -1 = nothing
  std::vector<FaceCam> faces;

  explicit RenderBuffers(const PinholeCamera& c) : cam(c) {
    if (c.width <= 0 || c.height <= 0 || !(c.fx > 0) || !(c.fy > 0))
      throw std::invalid_argument("synthetic renderer: camera needs a positive size and focal length");
    xn.resize(c.width);
    yn.resize(c.height);
    for (int u = 0; u < c.width; ++u) xn[u] = static_cast<float>((u - c.cx) / c.fx);
    for (int v = 0; v < c.height; ++v) yn[v] = static_cast<float>((v - c.cy) / c.fy);
    z.create(c.height, c.width, CV_32F);
    id.create(c.height, c.width, CV_32S);
  }
};

namespace {

void prepare_faces(const Scene& scene, const Eigen::Isometry3d& T_world_camera, const PinholeCamera& cam,
                   const Eigen::Vector3d& light_gain, double light_strength, std::vector<FaceCam>& fc,
                   std::vector<char>& visible, std::vector<Poly>& polys) {
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  const Eigen::Matrix3d R = T_cw.linear();
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const std::size_t nf = scene.faces.size();
  fc.resize(nf);
  visible.assign(nf, 0);
  polys.resize(nf);
  constexpr int kN = 1 << TextureSet::kLog2Size;
  for (std::size_t i = 0; i < nf; ++i) {
    const Face& f = scene.faces[i];
    const Eigen::Vector3d c = T_cw * f.center;
    const Eigen::Vector3d n = R * f.normal;
    const double d = n.dot(c);
    if (d >= -1e-12) continue;  // camera behind or in the plane of the face
    const Eigen::Vector3d u = R * f.axis_u;
    const Eigen::Vector3d v = R * f.axis_v;
    Poly quad;
    quad.n = 4;
    quad.p[0] = c - f.half_u * u - f.half_v * v;
    quad.p[1] = c + f.half_u * u - f.half_v * v;
    quad.p[2] = c + f.half_u * u + f.half_v * v;
    quad.p[3] = c - f.half_u * u + f.half_v * v;
    Poly clipped = clip_near(quad);
    if (clipped.n < 3) continue;
    for (int k = 0; k < clipped.n; ++k) {
      const Eigen::Vector3d& p = clipped.p[k];
      clipped.p[k] = Eigen::Vector3d(cam.fx * p.x() / p.z() + cam.cx, cam.fy * p.y() / p.z() + cam.cy, p.z());
    }
    polys[i] = clipped;
    visible[i] = 1;
    FaceCam& o = fc[i];
    o.d = d;
    o.nx = static_cast<float>(n.x());
    o.ny = static_cast<float>(n.y());
    o.nz = static_cast<float>(n.z());
    o.ux = static_cast<float>(u.x());
    o.uy = static_cast<float>(u.y());
    o.uz = static_cast<float>(u.z());
    o.u0 = static_cast<float>(f.half_u - u.dot(c));
    o.vx = static_cast<float>(v.x());
    o.vy = static_cast<float>(v.y());
    o.vz = static_cast<float>(v.z());
    o.v0 = static_cast<float>(f.half_v - v.dot(c));
    const Material& m = scene.materials.at(static_cast<std::size_t>(f.material));
    const double shade = (1.0 - light_strength) + light_strength * std::max(0.0, f.normal.dot(light));
    for (int ch = 0; ch < 3; ++ch) o.k[ch] = static_cast<float>(255.0 * m.bgr[ch] * shade * light_gain[ch]);
    constexpr float kLane = 255.0f * 256.0f;  // a bilinear lane of the packed table at full scale
    o.albedo0 = 1.0f - m.contrast;
    o.albedo1 = 2.0f * m.contrast / kLane;
    o.tint0 = 1.0f - m.tint;
    o.tint1 = 2.0f * m.tint / kLane;
    o.inv_texel = 1.0f / m.texel_m;
    // footprint^2 / texel^2 = z^2 |ray|^2 / (fx fy cos) / texel^2, cos = -d / (z |ray|).
    o.level_k = static_cast<float>(1.0 / (cam.fx * cam.fy * -d * m.texel_m * m.texel_m));
    o.off_u = std::fmod(f.texture_offset.x(), static_cast<float>(kN));
    o.off_v = std::fmod(f.texture_offset.y(), static_cast<float>(kN));
  }
}

/// Fills the z-buffer and face ids of rows [r0, r1) from the prepared faces.
void raster_rows(const Scene& scene, const std::vector<FaceCam>& fc, const std::vector<char>& visible,
                 const std::vector<Poly>& polys, RenderBuffers& b, int r0, int r1) {
  const int W = b.cam.width;
  for (int v = r0; v < r1; ++v) {
    float* zr = b.z.ptr<float>(v);
    int* ir = b.id.ptr<int>(v);
    std::fill(zr, zr + W, std::numeric_limits<float>::infinity());
    std::fill(ir, ir + W, -1);
  }
  const float* xn = b.xn.data();
  for (std::size_t i = 0; i < scene.faces.size(); ++i) {
    if (!visible[i]) continue;
    const Poly& P = polys[i];
    double ymin = P.p[0].y(), ymax = ymin;
    for (int k = 1; k < P.n; ++k) {
      ymin = std::min(ymin, P.p[k].y());
      ymax = std::max(ymax, P.p[k].y());
    }
    const int v0 = std::max(r0, static_cast<int>(std::ceil(ymin - kEdgeEps)));
    const int v1 = std::min(r1 - 1, static_cast<int>(std::floor(ymax + kEdgeEps)));
    if (v0 > v1) continue;
    const FaceCam& f = fc[i];
    const double nx = static_cast<double>(f.nx), d = f.d;
    const int fid = static_cast<int>(i);
    for (int v = v0; v <= v1; ++v) {
      // Span of the convex polygon on this row.
      double xl = std::numeric_limits<double>::infinity(), xr = -xl;
      for (int k = 0; k < P.n; ++k) {
        const Eigen::Vector3d& a = P.p[k];
        const Eigen::Vector3d& c = P.p[(k + 1) % P.n];
        const double lo = std::min(a.y(), c.y()), hi = std::max(a.y(), c.y());
        if (v < lo - kEdgeEps || v > hi + kEdgeEps) continue;
        if (hi - lo < 1e-12) {
          xl = std::min({xl, a.x(), c.x()});
          xr = std::max({xr, a.x(), c.x()});
        } else {
          const double t = std::clamp((v - a.y()) / (c.y() - a.y()), 0.0, 1.0);
          const double x = a.x() + t * (c.x() - a.x());
          xl = std::min(xl, x);
          xr = std::max(xr, x);
        }
      }
      const int u0 = std::max(0, static_cast<int>(std::ceil(std::max(xl - kEdgeEps, -1.0))));
      const int u1 = std::min(W - 1, static_cast<int>(std::floor(std::min(xr + kEdgeEps, W + 1.0))));
      if (u0 > u1) continue;
      // Ray (xn, yn, 1) meets n.X = d at z = d / (n . ray); n . ray is linear along the row.
      const double den0 = static_cast<double>(f.ny) * b.yn[v] + static_cast<double>(f.nz);
      float* zr = b.z.ptr<float>(v);
      int* ir = b.id.ptr<int>(v);
      for (int u = u0; u <= u1; ++u) {
        const double den = den0 + nx * xn[u];
        if (den >= 0) continue;
        const float z = static_cast<float>(d / den);
        if (z < zr[u]) {
          zr[u] = z;
          ir[u] = fid;
        }
      }
    }
  }
}

/// Band-parallel driver: one call per band when threads > 1, else a direct call.
template <class Fn>
void for_rows(int rows, int threads, Fn fn) {
  if (threads <= 1) {
    fn(0, rows);
    return;
  }
  const int bands = std::min(rows, threads * 4);
  cv::parallel_for_(
      cv::Range(0, bands),
      [&](const cv::Range& r) {
        for (int k = r.start; k < r.end; ++k) fn(rows * k / bands, rows * (k + 1) / bands);
      },
      threads);
}

/// Inverse standard normal CDF on 65536 equiprobable cells, rescaled to unit variance.
std::vector<float> make_gauss_table() {
  constexpr int kN = 1 << 16;
  std::vector<double> x(kN);
  double guess = -4.0;
  for (int k = 0; k < kN; ++k) {
    const double p = (k + 0.5) / kN;
    double t = guess;
    for (int it = 0; it < 50; ++it) {
      const double cdf = 0.5 * std::erfc(-t / std::sqrt(2.0));
      const double pdf = std::exp(-0.5 * t * t) / std::sqrt(2.0 * 3.14159265358979323846);
      const double step = (cdf - p) / pdf;
      t -= step;
      if (std::abs(step) < 1e-12) break;
    }
    x[k] = t;
    guess = t;
  }
  double var = 0;
  for (double v : x) var += v * v;
  var /= kN;
  std::vector<float> out(kN);
  for (int k = 0; k < kN; ++k) out[k] = static_cast<float>(x[k] / std::sqrt(var));
  return out;
}

inline int floor_log2(float r) {
  std::uint32_t bits;
  std::memcpy(&bits, &r, 4);
  return static_cast<int>((bits >> 23) & 0xFF) - 127;
}

}  // namespace

Quantisation parse_quantisation(const std::string& name) {
  if (name == "none") return Quantisation::kNone;
  if (name == "step") return Quantisation::kStep;
  if (name == "disparity") return Quantisation::kDisparity;
  throw std::invalid_argument("unknown quantisation '" + name + "' (expected none, step or disparity)");
}

SensorOptions default_sensor(SceneKind kind) {
  SensorOptions o;
  o.T_color_depth.translation() = Eigen::Vector3d(-0.025, 0, 0);  // colour camera 2.5 cm right
  if (kind == SceneKind::kBoxes) {
    o.depth_camera = {1280, 720, 640.0, 640.0, 639.5, 359.5};     // ~90 x 59 deg
    o.color_camera = {1920, 1080, 1380.0, 1380.0, 959.5, 539.5};  // ~70 x 43 deg
    o.T_color_depth.translation() = Eigen::Vector3d(-0.015, 0, 0);
    o.depth_min_m = 0.1;
    o.depth_max_m = 3.0;
    // Stereo: sigma_z = z^2 sigma_d / (f b) with sigma_d = 0.08 px, f b = 32 px m.
    o.noise_c0_m = 0.0001;
    o.noise_c2 = 0.0025;
    o.noise_z0_m = 0.0;
    o.quantisation = Quantisation::kDisparity;
    o.disparity_step_px = 1.0 / 32.0;
    o.stereo_baseline_m = 0.05;
  }
  return o;
}

FrameEffects frame_effects(const SensorOptions& o, std::uint64_t frame) {
  FrameEffects e;
  constexpr std::uint64_t kBlur = 0xB1u, kExposure = 0xE7u, kNoisy = 0x7Au;
  if (hash_uniform(o.seed, frame, kNoisy) < o.noisy_share) e.noise_scale = o.noisy_scale;
  if (o.blur_px > 0 && hash_uniform(o.seed, frame, kBlur) < o.blur_share) {
    e.blurred = true;
    e.blur_px = o.blur_px;
    e.blur_angle_rad = 3.14159265358979323846 * hash_uniform(o.seed, frame, kBlur + 1);
  }
  if (hash_uniform(o.seed, frame, kExposure) < o.exposure_share) {
    e.exposure_changed = true;
    const double g = o.exposure_gain_min +
                     (o.exposure_gain_max - o.exposure_gain_min) * hash_uniform(o.seed, frame, kExposure + 1);
    for (int ch = 0; ch < 3; ++ch)
      e.gain_bgr[ch] =
          g * (1.0 + o.color_shift * (2.0 * hash_uniform(o.seed, frame, kExposure + 2 + ch) - 1.0));
  }
  return e;
}

Renderer::Renderer(const SensorOptions& options) : options_(options) {
  depth_buf_ = std::make_unique<RenderBuffers>(options.depth_camera);
  color_buf_ = std::make_unique<RenderBuffers>(options.color_camera);
  textures_ = shared_textures();
  gauss_table_ = make_gauss_table();
}

Renderer::~Renderer() = default;

void Renderer::rasterise(const Scene& scene, const Eigen::Isometry3d& T_world_camera, RenderBuffers& b) {
  std::vector<char> visible;
  std::vector<Poly> polys;
  prepare_faces(scene, T_world_camera, b.cam, Eigen::Vector3d::Ones(), options_.light_strength, b.faces,
                visible, polys);
  for_rows(b.cam.height, options_.threads,
           [&](int r0, int r1) { raster_rows(scene, b.faces, visible, polys, b, r0, r1); });
}

cv::Mat Renderer::exact_depth(const Scene& scene, const PinholeCamera& camera,
                              const Eigen::Isometry3d& T_world_camera, cv::Mat* face_ids) {
  RenderBuffers b(camera);
  rasterise(scene, T_world_camera, b);
  cv::Mat out(camera.height, camera.width, CV_32F);
  for (int v = 0; v < camera.height; ++v) {
    const float* z = b.z.ptr<float>(v);
    const int* id = b.id.ptr<int>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < camera.width; ++u) o[u] = id[u] >= 0 ? z[u] : 0.0f;
  }
  if (face_ids) *face_ids = b.id.clone();
  return out;
}

RenderedFrame Renderer::render(const Scene& scene, const Eigen::Isometry3d& T_world_depth,
                               std::uint64_t frame) {
  RenderedFrame out;
  out.effects = frame_effects(options_, frame);
  const SensorOptions& o = options_;

  // ---- depth camera -------------------------------------------------------------
  RenderBuffers& db = *depth_buf_;
  rasterise(scene, T_world_depth, db);
  out.depth.create(db.cam.height, db.cam.width, CV_32F);
  const double cos_graze =
      o.grazing_deg >= 90 ? -1.0 : std::cos(o.grazing_deg * 3.14159265358979323846 / 180.0);
  const std::uint64_t frame_key = mix64(mix64(o.seed ^ 0xD3E7ull) ^ mix64(frame));
  const float* gauss = gauss_table_.data();
  const double fb = db.cam.fx * o.stereo_baseline_m;
  const bool noisy = (o.noise_c0_m != 0 || o.noise_c2 != 0) && out.effects.noise_scale != 0;
  const double c0 = o.noise_c0_m * out.effects.noise_scale, c2 = o.noise_c2 * out.effects.noise_scale;
  const std::uint32_t drop_threshold =
      static_cast<std::uint32_t>(std::clamp(o.dropout_share, 0.0, 1.0) * 16777216.0);
  for_rows(db.cam.height, o.threads, [&](int r0, int r1) {
    for (int v = r0; v < r1; ++v) {
      const float* zr = db.z.ptr<float>(v);
      const int* ir = db.id.ptr<int>(v);
      float* outr = out.depth.ptr<float>(v);
      const double yn = db.yn[v];
      for (int u = 0; u < db.cam.width; ++u) {
        outr[u] = 0.0f;
        if (ir[u] < 0) continue;
        double z = zr[u];
        if (z < o.depth_min_m || z > o.depth_max_m) continue;
        const double xn = db.xn[u];
        const double cosi = -db.faces[ir[u]].d / (z * std::sqrt(1.0 + xn * xn + yn * yn));
        if (cosi < cos_graze) continue;
        const std::uint64_t h = mix64(frame_key + static_cast<std::uint64_t>(v) * db.cam.width + u);
        if (drop_threshold && static_cast<std::uint32_t>(h >> 40) < drop_threshold) continue;
        if (noisy) {
          const double dz = z - o.noise_z0_m;
          z += (c0 + c2 * dz * dz) * gauss[h & 0xFFFF];
        }
        switch (o.quantisation) {
          case Quantisation::kNone:
            break;
          case Quantisation::kStep:
            z = static_cast<double>(static_cast<std::int64_t>(z / o.quant_step_m + 0.5)) * o.quant_step_m;
            break;
          case Quantisation::kDisparity: {
            const double disp =
                static_cast<double>(static_cast<std::int64_t>(fb / z / o.disparity_step_px + 0.5)) *
                o.disparity_step_px;
            z = disp > 0 ? fb / disp : 0.0;
            break;
          }
        }
        if (z < o.depth_min_m || z > o.depth_max_m) continue;  // the measurement, too, stays in range
        outr[u] = static_cast<float>(z);
      }
    }
  });

  // ---- colour camera ------------------------------------------------------------
  RenderBuffers& cb = *color_buf_;
  {
    std::vector<char> visible;
    std::vector<Poly> polys;
    const Eigen::Isometry3d T_world_color = T_world_depth * o.T_color_depth.inverse();
    prepare_faces(scene, T_world_color, cb.cam, out.effects.gain_bgr, o.light_strength, cb.faces, visible,
                  polys);
    for_rows(cb.cam.height, o.threads,
             [&](int r0, int r1) { raster_rows(scene, cb.faces, visible, polys, cb, r0, r1); });
  }
  out.color.create(cb.cam.height, cb.cam.width, CV_8UC3);
  const TextureSet& tex = *textures_;
  // Everything the loop reads is held in locals: the uint8 stores below may alias any
  // object, so reads through members would be reloaded after every store.
  const int levels = std::min(static_cast<int>(tex.levels.size()), 16);
  const std::uint8_t* level_data[16];
  std::size_t level_step[16];
  int level_mask[16];
  for (int l = 0; l < levels; ++l) {
    level_data[l] = tex.levels[l].data;
    level_step[l] = tex.levels[l].step[0];
    level_mask[l] = tex.levels[l].cols - 1;
  }
  const FaceCam* faces = cb.faces.data();
  const float* xn_table = cb.xn.data();
  const float* yn_table = cb.yn.data();
  const int width = cb.cam.width;
  for_rows(cb.cam.height, o.threads, [&](int r0, int r1) {
    for (int v = r0; v < r1; ++v) {
      const float* zr = cb.z.ptr<float>(v);
      const int* ir = cb.id.ptr<int>(v);
      std::uint8_t* outr = out.color.ptr<std::uint8_t>(v);
      const float yn = yn_table[v];
      for (int u = 0; u < width; ++u) {
        std::uint8_t* px = outr + 3 * u;
        const int id = ir[u];
        if (id < 0) {
          px[0] = px[1] = px[2] = 0;
          continue;
        }
        const FaceCam& f = faces[id];
        const float z = zr[u];
        const float xn = xn_table[u];
        // Surface coordinates [m] anchored to the face.
        const float a = z * (f.ux * xn + f.uy * yn + f.uz) + f.u0;
        const float b = z * (f.vx * xn + f.vy * yn + f.vz) + f.v0;
        // Mip level: the pixel footprint on the surface (geometric mean of its axes).
        const float r = z * std::sqrt(1.0f + xn * xn + yn * yn);
        const int e = floor_log2(r * r * r * f.level_k);
        const int level = std::min(levels - 1, e > 0 ? e >> 1 : 0);
        const std::uint8_t* P = level_data[level];
        const std::size_t step = level_step[level];
        const int mask = level_mask[level];
        const float scale = 1.0f / static_cast<float>(1 << level);
        const float s = (a * f.inv_texel + f.off_u) * scale - 0.5f;
        const float t = (b * f.inv_texel + f.off_v) * scale - 0.5f;
        const int si = fast_floor(s), ti = fast_floor(t);
        const std::uint32_t ws = static_cast<std::uint32_t>((s - si) * 256.0f);
        const std::uint32_t wt = static_cast<std::uint32_t>((t - ti) * 256.0f);
        const std::uint32_t w00 = ((256 - ws) * (256 - wt)) >> 8, w01 = (ws * (256 - wt)) >> 8,
                            w10 = ((256 - ws) * wt) >> 8, w11 = 256 - w00 - w01 - w10;
        const int s0 = si & mask, t0 = ti & mask, s1 = (s0 + 1) & mask, t1 = (t0 + 1) & mask;
        std::uint32_t q00, q01, q10, q11;
        std::memcpy(&q00, P + t0 * step + 4 * s0, 4);
        std::memcpy(&q01, P + t0 * step + 4 * s1, 4);
        std::memcpy(&q10, P + t1 * step + 4 * s0, 4);
        std::memcpy(&q11, P + t1 * step + 4 * s1, 4);
        // Bilinear on four packed 8-bit channels, two 16-bit lanes at a time.
        constexpr std::uint32_t kM = 0x00FF00FFu;
        const std::uint32_t lo = (q00 & kM) * w00 + (q01 & kM) * w01 + (q10 & kM) * w10 + (q11 & kM) * w11;
        const std::uint32_t hi = ((q00 >> 8) & kM) * w00 + ((q01 >> 8) & kM) * w01 + ((q10 >> 8) & kM) * w10 +
                                 ((q11 >> 8) & kM) * w11;
        const float albedo = f.albedo0 + f.albedo1 * static_cast<float>(hi >> 16);
        const float c0 = f.k[0] * albedo * (f.tint0 + f.tint1 * static_cast<float>(lo & 0xFFFF));
        const float c1 = f.k[1] * albedo * (f.tint0 + f.tint1 * static_cast<float>(hi & 0xFFFF));
        const float c2 = f.k[2] * albedo * (f.tint0 + f.tint1 * static_cast<float>(lo >> 16));
        px[0] = static_cast<std::uint8_t>(std::min(c0, 254.5f) + 0.5f);
        px[1] = static_cast<std::uint8_t>(std::min(c1, 254.5f) + 0.5f);
        px[2] = static_cast<std::uint8_t>(std::min(c2, 254.5f) + 0.5f);
      }
    }
  });

  if (out.effects.blurred) {
    // Linear motion blur: a line kernel of blur_px along blur_angle.
    const double L = out.effects.blur_px;
    const int half = static_cast<int>(std::ceil(L / 2));
    cv::Mat k = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
    const int samples = std::max(2, static_cast<int>(std::ceil(L * 4)));
    const double ca = std::cos(out.effects.blur_angle_rad), sa = std::sin(out.effects.blur_angle_rad);
    for (int i = 0; i < samples; ++i) {
      const double r = L * ((i + 0.5) / samples - 0.5);
      const double x = half + r * ca, y = half + r * sa;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      const double fx = x - x0, fy = y - y0;
      auto add = [&](int xx, int yy, double w) {
        if (xx >= 0 && yy >= 0 && xx < k.cols && yy < k.rows) k.at<float>(yy, xx) += static_cast<float>(w);
      };
      add(x0, y0, (1 - fx) * (1 - fy));
      add(x0 + 1, y0, fx * (1 - fy));
      add(x0, y0 + 1, (1 - fx) * fy);
      add(x0 + 1, y0 + 1, fx * fy);
    }
    k /= cv::sum(k)[0];
    cv::Mat blurred;
    cv::filter2D(out.color, blurred, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    out.color = blurred;
  }
  return out;
}

bool box_fully_visible(const BoxState& box, const PinholeCamera& camera,
                       const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Isometry3d T_camera_box = T_world_camera.inverse() * box.T_world_box;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner(((k & 1) ? 0.5 : -0.5) * box.size_m.x(),
                                 ((k & 2) ? 0.5 : -0.5) * box.size_m.y(),
                                 ((k & 4) ? 0.5 : -0.5) * box.size_m.z());
    const Eigen::Vector3d q = T_camera_box * corner;
    if (q.z() <= kNear) return false;
    const double u = camera.fx * q.x() / q.z() + camera.cx;
    const double v = camera.fy * q.y() / q.z() + camera.cy;
    if (u < -0.5 || v < -0.5 || u > camera.width - 0.5 || v > camera.height - 0.5) return false;
  }
  return true;
}

std::vector<Eigen::Vector3d> sample_visible_surface(const Scene& scene, const PinholeCamera& camera,
                                                    const std::vector<Eigen::Isometry3d>& T_world_cameras,
                                                    double spacing_m, double depth_min_m, double depth_max_m,
                                                    int stride) {
  // Samples per face, in the order of sample_surface().
  std::vector<Eigen::Vector3d> samples = sample_surface(scene, spacing_m);
  std::vector<int> face_of(samples.size());
  {
    std::size_t k = 0;
    for (std::size_t i = 0; i < scene.faces.size(); ++i) {
      const Face& f = scene.faces[i];
      const std::size_t n =
          static_cast<std::size_t>(std::max(1, static_cast<int>(std::ceil(2 * f.half_u / spacing_m)))) *
          static_cast<std::size_t>(std::max(1, static_cast<int>(std::ceil(2 * f.half_v / spacing_m))));
      for (std::size_t j = 0; j < n; ++j) face_of[k++] = static_cast<int>(i);
    }
  }
  std::vector<char> seen(samples.size(), 0);
  RenderBuffers b(camera);
  std::vector<char> visible;
  std::vector<Poly> polys;
  for (std::size_t p = 0; p < T_world_cameras.size(); p += static_cast<std::size_t>(std::max(1, stride))) {
    prepare_faces(scene, T_world_cameras[p], camera, Eigen::Vector3d::Ones(), 0.0, b.faces, visible, polys);
    raster_rows(scene, b.faces, visible, polys, b, 0, camera.height);
    const Eigen::Isometry3d T_cw = T_world_cameras[p].inverse();
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (seen[k]) continue;
      const Eigen::Vector3d q = T_cw * samples[k];
      if (q.z() < depth_min_m || q.z() > depth_max_m) continue;
      const int u = static_cast<int>(std::lround(camera.fx * q.x() / q.z() + camera.cx));
      const int v = static_cast<int>(std::lround(camera.fy * q.y() / q.z() + camera.cy));
      if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
      if (b.id.at<int>(v, u) == face_of[k]) seen[k] = 1;
    }
  }
  std::vector<Eigen::Vector3d> out;
  for (std::size_t k = 0; k < samples.size(); ++k)
    if (seen[k]) out.push_back(samples[k]);
  return out;
}

}  // namespace rgbdflow::synth
