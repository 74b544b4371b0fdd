// TsdfVolume: grids, integration of depth frames and points, statistics, .vdb I/O.
// Mesh extraction and rendering are in tsdf_extract.cpp.
#include "rgbdflow/tsdf/tsdf_volume.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <openvdb/io/File.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/ValueTransformer.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "rgbdflow/io/atomic_file.hpp"
#include "tsdf_volume_internal.hpp"

namespace rgbdflow::vdb {

const char* fusion_mode_name(FusionMode mode) { return mode == FusionMode::kWta ? "wta" : "weighted"; }

std::optional<FusionMode> parse_fusion_mode(const std::string& name) {
  if (name == "weighted") return FusionMode::kWeighted;
  if (name == "wta") return FusionMode::kWta;
  return std::nullopt;
}

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Open-addressing set of 64-bit leaf keys (linear probing); one per thread while
/// allocating, so inserting costs a few ns and needs no lock.
class KeySet {
 public:
  KeySet() { table_.assign(1u << 12, kEmpty); }
  void insert(std::uint64_t key) {
    if (key == last_) return;  // consecutive pixels mostly hit the same leaves
    last_ = key;
    if ((size_ + 1) * 2 > table_.size()) grow();
    put(key);
  }
  template <class F>
  void for_each(F&& f) const {
    for (std::uint64_t k : table_)
      if (k != kEmpty) f(k);
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static std::size_t hash(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<std::size_t>(k);
  }
  void put(std::uint64_t key) {
    const std::size_t mask = table_.size() - 1;
    for (std::size_t i = hash(key) & mask;; i = (i + 1) & mask) {
      if (table_[i] == key) return;
      if (table_[i] == kEmpty) {
        table_[i] = key;
        ++size_;
        return;
      }
    }
  }
  void grow() {
    std::vector<std::uint64_t> old(table_.size() * 2, kEmpty);
    old.swap(table_);
    size_ = 0;
    for (std::uint64_t k : old)
      if (k != kEmpty) put(k);
  }
  std::vector<std::uint64_t> table_;
  std::size_t size_ = 0;
  std::uint64_t last_ = kEmpty;
};

/// Visits the leaf cells (edge 1 in "leaf units") crossed by the segment a -> b
/// (Amanatides & Woo 3-D DDA).
template <class Visit>
void walk_leaves(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  int c[3] = {static_cast<int>(std::floor(a.x())), static_cast<int>(std::floor(a.y())),
              static_cast<int>(std::floor(a.z()))};
  const int e[3] = {static_cast<int>(std::floor(b.x())), static_cast<int>(std::floor(b.y())),
                    static_cast<int>(std::floor(b.z()))};
  visit(c[0], c[1], c[2]);
  const Eigen::Vector3f d = b - a;
  int step[3];
  float t_max[3], t_delta[3];
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0) {
      step[i] = 1;
      t_delta[i] = 1.0f / d[i];
      t_max[i] = (static_cast<float>(c[i] + 1) - a[i]) * t_delta[i];
    } else if (d[i] < 0) {
      step[i] = -1;
      t_delta[i] = -1.0f / d[i];
      t_max[i] = (a[i] - static_cast<float>(c[i])) * t_delta[i];
    } else {
      step[i] = 0;
      t_delta[i] = kInf;
      t_max[i] = kInf;
    }
  }
  const int max_steps = std::abs(e[0] - c[0]) + std::abs(e[1] - c[1]) + std::abs(e[2] - c[2]);
  for (int n = 0; n < max_steps; ++n) {
    const int i = (t_max[0] < t_max[1]) ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    if (t_max[i] > 1.0f) break;
    c[i] += step[i];
    t_max[i] += t_delta[i];
    visit(c[0], c[1], c[2]);
  }
}

inline int floor_div8(int v) { return v >> 3; }  // arithmetic shift: floor for negatives

/// Per-frame constants of the voxel update.
struct FrameParams {
  Eigen::Matrix3f R_cw;  ///< world -> camera rotation
  Eigen::Vector3f t_cw;
  float fx, fy, cx, cy;
  int width, height;
  float dmin, dmax, trunc, voxel;
  bool falloff = false;
  const cv::Mat* depth;
  // colour
  bool use_color = false;
  bool color_same_pixel = false;  ///< colour registered to depth: reuse (u, v)
  Eigen::Matrix3f R_cd;
  Eigen::Vector3f t_cd;
  float cfx, cfy, ccx, ccy;
  int cwidth, cheight;
  const cv::Mat* color;
  // fusion rule
  FusionMode mode;
  float max_weight;
  float band;        ///< 1 + wta_band
  bool frame_score;  ///< else range confidence per pixel
  float score;
  // far field: per-pixel weight (nullptr = 1), its wta score unit, untouchable voxels
  const cv::Mat* weight = nullptr;
  float weight_score = 0;
  float max_voxel_weight = std::numeric_limits<float>::infinity();
};

inline float range_score(float z) {
  const float s = structured_light_sigma_m(z);
  return 1.0f / (s * s);
}

/// Raw buffers of one slot's leaves, fetched once per leaf: LeafBuffer::data()
/// checks for out-of-core data on every call.
struct LeafData {
  explicit LeafData(const LeafSlot& s)
      : slot(s),
        D(s.tsdf->buffer().data()),
        W(s.weight->buffer().data()),
        S(s.score ? s.score->buffer().data() : nullptr),
        C(s.color ? s.color->buffer().data() : nullptr) {}
  const LeafSlot& slot;
  float* D;
  float* W;
  float* S;
  openvdb::Vec3s* C;
};

/// Applies one observation to voxel n of a slot. Returns true when it changed.
inline bool fuse_voxel(const LeafData& l, openvdb::Index n, float tsdf, float w_obs, float score,
                       const FrameParams& fp, const float* rgb) {
  const float w = l.W[n];
  float w_old = w;
  if (fp.mode == FusionMode::kWta) {
    if (w <= 0.0f || score > l.S[n] * fp.band) {
      w_old = 0.0f;  // replace: the better observation wins
      l.S[n] = score;
      l.slot.score->setValueOn(n);
    } else if (score * fp.band >= l.S[n]) {
      l.S[n] = std::max(l.S[n], score);  // comparable quality: average
    } else {
      return false;  // a worse observation: discarded
    }
  }
  const float wn = w_old + w_obs;
  l.D[n] = (w_old * (w_old > 0 ? l.D[n] : 0.0f) + w_obs * tsdf) / wn;
  l.W[n] = std::min(wn, fp.max_weight);
  l.slot.tsdf->setValueOn(n);
  l.slot.weight->setValueOn(n);
  if (rgb && l.C) {
    openvdb::Vec3s& c = l.C[n];
    const float a = w_old / wn, b = w_obs / wn;
    c = openvdb::Vec3s(a * c[0] + b * rgb[0], a * c[1] + b * rgb[1], a * c[2] + b * rgb[2]);
    l.slot.color->setValueOn(n);
  }
  return true;
}

/// Block-projective update of one leaf: every voxel is projected into the depth
/// image. Returns the number of voxels changed.
std::int64_t update_leaf(const LeafSlot& s, const FrameParams& fp) {
  const openvdb::Coord& o = s.origin;
  const Eigen::Vector3f o_w(static_cast<float>(o.x()) * fp.voxel, static_cast<float>(o.y()) * fp.voxel,
                            static_cast<float>(o.z()) * fp.voxel);
  const Eigen::Vector3f base = fp.R_cw * o_w + fp.t_cw;
  const Eigen::Vector3f dx = fp.R_cw.col(0) * fp.voxel;
  const Eigen::Vector3f dy = fp.R_cw.col(1) * fp.voxel;
  const Eigen::Vector3f dz = fp.R_cw.col(2) * fp.voxel;
  const float u_max = static_cast<float>(fp.width) - 0.5f;
  const float v_max = static_cast<float>(fp.height) - 0.5f;
  const LeafData leaf(s);
  std::int64_t changed = 0;
  for (int x = 0; x < 8; ++x) {
    for (int y = 0; y < 8; ++y) {
      Eigen::Vector3f p = base + static_cast<float>(x) * dx + static_cast<float>(y) * dy;
      for (int z = 0; z < 8; ++z, p += dz) {
        if (p.z() < fp.dmin - fp.trunc || p.z() <= 1e-4f) continue;
        const float iz = 1.0f / p.z();
        const float uf = fp.fx * p.x() * iz + fp.cx;
        const float vf = fp.fy * p.y() * iz + fp.cy;
        if (!(uf >= -0.5f && uf < u_max && vf >= -0.5f && vf < v_max)) continue;
        const int u = static_cast<int>(uf + 0.5f);
        const int v = static_cast<int>(vf + 0.5f);
        const float d = fp.depth->ptr<float>(v)[u];
        if (!(d >= fp.dmin && d <= fp.dmax)) continue;  // also rejects NaN
        const float sdf = d - p.z();
        if (sdf < -fp.trunc) continue;
        const float tsdf = std::min(sdf, fp.trunc);
        const openvdb::Index n = static_cast<openvdb::Index>((x << 6) | (y << 3) | z);
        float w_px = 1.0f;
        if (fp.weight) {
          w_px = fp.weight->ptr<float>(v)[u];
          if (!(w_px > 0.0f) || leaf.W[n] > fp.max_voxel_weight) continue;
        }
        float rgb_buf[3];
        const float* rgb = nullptr;
        if (fp.use_color && sdf < fp.trunc) {
          int cu = u, cv = v;
          bool ok = true;
          if (!fp.color_same_pixel) {
            const Eigen::Vector3f pc = fp.R_cd * p + fp.t_cd;
            ok = pc.z() > 1e-4f;
            if (ok) {
              const float cuf = fp.cfx * pc.x() / pc.z() + fp.ccx;
              const float cvf = fp.cfy * pc.y() / pc.z() + fp.ccy;
              ok = cuf >= -0.5f && cvf >= -0.5f && cuf < static_cast<float>(fp.cwidth) - 0.5f &&
                   cvf < static_cast<float>(fp.cheight) - 0.5f;
              cu = static_cast<int>(cuf + 0.5f);
              cv = static_cast<int>(cvf + 0.5f);
            }
          }
          if (ok) {
            const std::uint8_t* bgr = fp.color->ptr<std::uint8_t>(cv) + 3 * cu;
            rgb_buf[0] = bgr[2];
            rgb_buf[1] = bgr[1];
            rgb_buf[2] = bgr[0];
            rgb = rgb_buf;
          }
        }
        float w_obs = w_px;
        if (fp.falloff && sdf < -fp.voxel) {
          w_obs *= (fp.trunc + sdf) / (fp.trunc - fp.voxel);
          if (!(w_obs > 1e-3f * w_px)) continue;
        }
        const float score = fp.frame_score ? fp.score : fp.weight ? w_px * fp.weight_score : range_score(d);
        if (fuse_voxel(leaf, n, tsdf, w_obs, score, fp, rgb)) ++changed;
      }
    }
  }
  return changed;
}

bool is_identity(const Eigen::Isometry3d& T) { return T.matrix().isIdentity(1e-9); }

}  // namespace

// --------------------------------------------------------------------------------

TsdfVolume::Impl::Impl(const TsdfOptions& o) : opt(o) {
  if (!(opt.voxel_m > 0) || !(opt.truncation_m > 0))
    throw std::invalid_argument("TsdfVolume: voxel_m and truncation_m must be > 0");
  openvdb::initialize();
}

void TsdfVolume::Impl::make_grids() {
  auto xf = openvdb::math::Transform::createLinearTransform(opt.voxel_m);
  tsdf = openvdb::FloatGrid::create(static_cast<float>(opt.truncation_m));
  tsdf->setTransform(xf);
  tsdf->setName("tsdf");
  tsdf->setGridClass(openvdb::GRID_LEVEL_SET);
  weight = openvdb::FloatGrid::create(0.0f);
  weight->setTransform(xf->copy());
  weight->setName("weight");
  if (opt.mode == FusionMode::kWta) {
    score = openvdb::FloatGrid::create(0.0f);
    score->setTransform(xf->copy());
    score->setName("score");
  }
  if (opt.color) {
    color = openvdb::Vec3SGrid::create(openvdb::Vec3s(0, 0, 0));
    color->setTransform(xf->copy());
    color->setName("color");
  }
}

std::uint32_t TsdfVolume::Impl::slot_for(const openvdb::Coord& origin) {
  const std::uint64_t key = leaf_key(floor_div8(origin.x()), floor_div8(origin.y()), floor_div8(origin.z()));
  auto it = slot_of.find(key);
  if (it != slot_of.end()) return it->second;
  LeafSlot s;
  s.origin = origin;
  s.tsdf = tsdf->tree().touchLeaf(origin);
  s.weight = weight->tree().touchLeaf(origin);
  if (score) s.score = score->tree().touchLeaf(origin);
  if (color) s.color = color->tree().touchLeaf(origin);
  const auto idx = static_cast<std::uint32_t>(slots.size());
  slots.push_back(s);
  dirty_flag.push_back(0);
  slot_of.emplace(key, idx);
  return idx;
}

void TsdfVolume::Impl::rebuild_slots() {
  slots.clear();
  slot_of.clear();
  dirty_flag.clear();
  dirty_list.clear();
  std::vector<openvdb::Coord> origins;
  for (auto it = tsdf->tree().cbeginLeaf(); it; ++it) origins.push_back(it->origin());
  for (const auto& o : origins) slot_for(o);
}

std::vector<std::uint32_t> TsdfVolume::Impl::drop_new_slots(std::size_t first,
                                                            const std::vector<std::uint8_t>& drop) {
  std::vector<std::uint32_t> remap(drop.size(), 0);
  std::size_t out = first;
  for (std::size_t k = 0; k < drop.size(); ++k) {
    LeafSlot s = slots[first + k];
    const openvdb::Coord& o = s.origin;
    const std::uint64_t key = leaf_key(floor_div8(o.x()), floor_div8(o.y()), floor_div8(o.z()));
    if (drop[k]) {
      delete tsdf->tree().root().stealNode<FloatLeaf>(o, tsdf->background(), false);
      delete weight->tree().root().stealNode<FloatLeaf>(o, 0.0f, false);
      if (score) delete score->tree().root().stealNode<FloatLeaf>(o, 0.0f, false);
      if (color) delete color->tree().root().stealNode<ColorLeaf>(o, color->background(), false);
      slot_of.erase(key);
      continue;
    }
    remap[k] = static_cast<std::uint32_t>(out);
    slots[out] = s;
    slot_of[key] = static_cast<std::uint32_t>(out);
    ++out;
  }
  slots.resize(out);
  dirty_flag.resize(out);
  return remap;
}

void TsdfVolume::Impl::mark_dirty(std::uint32_t slot) {
  if (!dirty_flag[slot]) {
    dirty_flag[slot] = 1;
    dirty_list.push_back(slot);
  }
}

// --------------------------------------------------------------------------------

TsdfVolume::TsdfVolume(const TsdfOptions& options) : impl_(std::make_unique<Impl>(options)) {
  impl_->make_grids();
}
TsdfVolume::TsdfVolume(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TsdfVolume::~TsdfVolume() = default;
TsdfVolume::TsdfVolume(TsdfVolume&&) noexcept = default;
TsdfVolume& TsdfVolume::operator=(TsdfVolume&&) noexcept = default;

std::unique_ptr<TsdfVolume> TsdfVolume::clone() const {
  auto impl = std::make_unique<Impl>(impl_->opt);
  impl->tsdf = impl_->tsdf->deepCopy();
  impl->weight = impl_->weight->deepCopy();
  if (impl_->score) impl->score = impl_->score->deepCopy();
  if (impl_->color) impl->color = impl_->color->deepCopy();
  impl->frames_integrated = impl_->frames_integrated;
  impl->frames_skipped = impl_->frames_skipped;
  impl->points_integrated = impl_->points_integrated;
  impl->far_field_integrated = impl_->far_field_integrated;
  impl->rebuild_slots();
  return std::unique_ptr<TsdfVolume>(new TsdfVolume(std::move(impl)));
}

const TsdfOptions& TsdfVolume::options() const { return impl_->opt; }

IntegrateResult TsdfVolume::integrate(const DepthObservation& obs) {
  return integrate_impl(obs, impl_->opt.depth_min_m, impl_->opt.depth_max_m, nullptr, 0.0f,
                        std::numeric_limits<float>::infinity());
}

IntegrateResult TsdfVolume::integrate_far_field(const FarFieldObservation& obs, const FarFieldOptions& o) {
  IntegrateResult res;
  if (obs.depth.empty()) {
    res.status = "empty depth image";
    return res;
  }
  if (obs.depth.type() != CV_32FC1 || obs.sigma_m.type() != CV_32FC1 ||
      obs.sigma_m.size() != obs.depth.size())
    throw std::invalid_argument(
        "TsdfVolume::integrate_far_field: depth and sigma_m must be CV_32FC1 of one size");
  const double sigma_ref = o.sigma_ref_m > 0 ? o.sigma_ref_m : depth_sigma_m(o.near_m);
  // w = min(1, (sigma_ref / sigma)^2): the share of one sensor observation
  cv::Mat weight(obs.depth.size(), CV_32F, cv::Scalar(0));
  for (int v = 0; v < obs.depth.rows; ++v) {
    const float* d = obs.depth.ptr<float>(v);
    const float* s = obs.sigma_m.ptr<float>(v);
    float* w = weight.ptr<float>(v);
    for (int u = 0; u < obs.depth.cols; ++u)
      if (d[u] > o.near_m && d[u] <= o.far_m && s[u] > 0)
        w[u] = static_cast<float>(std::min(1.0, sigma_ref * sigma_ref / (static_cast<double>(s[u]) * s[u])));
  }
  DepthObservation d{obs.depth,          obs.camera,  obs.color, obs.camera, Eigen::Isometry3d::Identity(),
                     obs.T_world_camera, std::nullopt};
  // integrate_impl counts frames; a far-field map is counted apart
  const std::int64_t frames = impl_->frames_integrated, skipped = impl_->frames_skipped;
  res = integrate_impl(d, o.near_m, o.far_m, &weight, static_cast<float>(1.0 / (sigma_ref * sigma_ref)),
                       o.max_voxel_weight);
  impl_->frames_integrated = frames;
  impl_->frames_skipped = skipped;
  if (res.integrated) ++impl_->far_field_integrated;
  return res;
}

IntegrateResult TsdfVolume::integrate_impl(const DepthObservation& obs, double depth_min_m,
                                           double depth_max_m, const cv::Mat* weight, float weight_score,
                                           float max_voxel_weight) {
  Impl& m = *impl_;
  const TsdfOptions& opt = m.opt;
  IntegrateResult res;
  auto skip = [&](std::string why) {
    ++m.frames_skipped;
    res.status = std::move(why);
    return res;
  };
  if (obs.depth.empty()) return skip("empty depth image");
  if (obs.depth.type() != CV_32FC1)
    throw std::invalid_argument("TsdfVolume::integrate: depth must be CV_32FC1 [m]");
  const PinholeCamera& K = obs.depth_camera;
  if (K.width != obs.depth.cols || K.height != obs.depth.rows || !(K.fx > 0) || !(K.fy > 0))
    return skip("depth camera intrinsics do not match the depth image");

  const Eigen::Isometry3f T_wc = obs.T_world_camera.cast<float>();
  const Eigen::Isometry3f T_cw = T_wc.inverse();
  const float voxel = static_cast<float>(opt.voxel_m);
  const float trunc = static_cast<float>(opt.truncation_m);
  const float dmin = static_cast<float>(depth_min_m), dmax = static_cast<float>(depth_max_m);

  // 1. Allocation: leaves crossed by each pixel's ray within +-trunc of its depth.
  const auto t0 = Clock::now();
  const int stride = std::max(1, opt.alloc_stride_px);
  // leaf units: voxel index + 0.5 (voxel centres at integers), divided by 8
  const float to_leaf = 1.0f / (voxel * 8.0f);
  const Eigen::Matrix3f R_leaf = T_wc.linear() * to_leaf;
  const Eigen::Vector3f t_leaf = T_wc.translation() * to_leaf + Eigen::Vector3f::Constant(0.5f / 8.0f);
  tbb::enumerable_thread_specific<KeySet> sets;
  tbb::combinable<std::int64_t> valid([] { return std::int64_t{0}; });
  const auto fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy);
  const auto cx = static_cast<float>(K.cx), cy = static_cast<float>(K.cy);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, (K.height + stride - 1) / stride, 8), [&](const tbb::blocked_range<int>& r) {
        KeySet& set = sets.local();
        std::int64_t n_valid = 0;
        for (int vi = r.begin(); vi != r.end(); ++vi) {
          const int v = vi * stride;
          const float* row = obs.depth.ptr<float>(v);
          for (int u = 0; u < K.width; u += stride) {
            const float d = row[u];
            if (!(d >= dmin && d <= dmax)) continue;
            if (weight && !(weight->ptr<float>(v)[u] > 0.0f)) continue;
            ++n_valid;
            const Eigen::Vector3f ray((static_cast<float>(u) - cx) / fx, (static_cast<float>(v) - cy) / fy,
                                      1.0f);
            const float z0 = std::max(d - trunc, 1e-3f);
            const Eigen::Vector3f a = R_leaf * (ray * z0) + t_leaf;
            const Eigen::Vector3f b = R_leaf * (ray * (d + trunc)) + t_leaf;
            walk_leaves(a, b, [&](int lx, int ly, int lz) { set.insert(leaf_key(lx, ly, lz)); });
          }
        }
        valid.local() += n_valid;
      });
  res.valid_pixels = valid.combine(std::plus<>());
  if (res.valid_pixels == 0) return skip("no valid depth pixel in [depth_min_m, depth_max_m]");

  std::vector<std::uint64_t> keys;
  for (const KeySet& s : sets) s.for_each([&](std::uint64_t k) { keys.push_back(k); });
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const std::size_t slots_before = m.slots.size();
  std::vector<std::uint32_t> touched;
  touched.reserve(keys.size());
  for (std::uint64_t k : keys) touched.push_back(m.slot_for(key_to_origin(k)));
  res.leaves_touched = static_cast<std::int64_t>(touched.size());
  res.alloc_ms = ms_since(t0);

  // 2. Block-projective update of the touched leaves.
  const auto t1 = Clock::now();
  FrameParams fp;
  fp.R_cw = T_cw.linear();
  fp.t_cw = T_cw.translation();
  fp.fx = fx;
  fp.fy = fy;
  fp.cx = cx;
  fp.cy = cy;
  fp.width = K.width;
  fp.height = K.height;
  fp.dmin = dmin;
  fp.dmax = dmax;
  fp.trunc = trunc;
  fp.voxel = voxel;
  fp.falloff = opt.weight_falloff && opt.truncation_m > opt.voxel_m;
  fp.depth = &obs.depth;
  fp.color = &obs.color;
  fp.use_color = opt.color && !obs.color.empty() && obs.color.type() == CV_8UC3 &&
                 obs.color_camera.width == obs.color.cols && obs.color_camera.height == obs.color.rows;
  const PinholeCamera& C = obs.color_camera;
  fp.color_same_pixel = fp.use_color && is_identity(obs.T_color_depth) && C.width == K.width &&
                        C.height == K.height && C.fx == K.fx && C.fy == K.fy && C.cx == K.cx && C.cy == K.cy;
  const Eigen::Isometry3f T_cd = obs.T_color_depth.cast<float>();
  fp.R_cd = T_cd.linear();
  fp.t_cd = T_cd.translation();
  fp.cfx = static_cast<float>(C.fx);
  fp.cfy = static_cast<float>(C.fy);
  fp.ccx = static_cast<float>(C.cx);
  fp.ccy = static_cast<float>(C.cy);
  fp.cwidth = C.width;
  fp.cheight = C.height;
  fp.mode = opt.mode;
  fp.max_weight = opt.max_weight;
  fp.band = 1.0f + static_cast<float>(opt.wta_band);
  fp.frame_score = obs.score.has_value();
  fp.score = static_cast<float>(obs.score.value_or(0.0));
  fp.weight = weight;
  fp.weight_score = weight_score;
  fp.max_voxel_weight = max_voxel_weight;

  std::vector<std::int64_t> changed(touched.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, touched.size(), 4),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        changed[i] = update_leaf(m.slots[touched[i]], fp);
                    });
  // Leaves allocated for this frame that no voxel update reached (ray segments
  // clipped by the image border or the behind-surface cut) are removed again.
  std::vector<std::uint8_t> unused(m.slots.size() - slots_before, 0);
  for (std::size_t i = 0; i < touched.size(); ++i)
    if (changed[i] == 0 && touched[i] >= slots_before) unused[touched[i] - slots_before] = 1;
  const std::vector<std::uint32_t> remap = m.drop_new_slots(slots_before, unused);
  for (std::size_t i = 0; i < touched.size(); ++i) {
    res.voxels_updated += changed[i];
    if (changed[i] == 0) continue;
    m.mark_dirty(touched[i] >= slots_before ? remap[touched[i] - slots_before] : touched[i]);
  }
  res.leaves_allocated = static_cast<std::int64_t>(m.slots.size() - slots_before);
  res.update_ms = ms_since(t1);
  res.integrated = true;
  ++m.frames_integrated;
  return res;
}

IntegrateResult TsdfVolume::integrate_points(const std::vector<Eigen::Vector3f>& points_world,
                                             const std::vector<std::array<std::uint8_t, 3>>& colors,
                                             const Eigen::Vector3d& origin_world,
                                             std::optional<double> score) {
  Impl& m = *impl_;
  const TsdfOptions& opt = m.opt;
  IntegrateResult res;
  if (points_world.empty()) {
    res.status = "no points";
    return res;
  }
  const bool with_color = m.color && colors.size() == points_world.size();
  const float voxel = static_cast<float>(opt.voxel_m);
  const float trunc = static_cast<float>(opt.truncation_m);
  FrameParams fp{};
  fp.mode = opt.mode;
  fp.max_weight = opt.max_weight;
  fp.band = 1.0f + static_cast<float>(opt.wta_band);
  const Eigen::Vector3f o = origin_world.cast<float>();
  for (std::size_t i = 0; i < points_world.size(); ++i) {
    const Eigen::Vector3f& p = points_world[i];
    if (!p.allFinite()) continue;
    const Eigen::Vector3f ray = p - o;
    const float r = ray.norm();
    if (r < 1e-3f) continue;
    ++res.valid_pixels;
    const Eigen::Vector3f dir = ray / r;
    const float s = score ? static_cast<float>(*score) : range_score(r);
    float rgb[3] = {0, 0, 0};
    if (with_color) {
      for (int c = 0; c < 3; ++c) rgb[c] = colors[i][c];
    }
    const float radius = static_cast<float>(opt.points_radius_m);
    const float radius2 = radius * radius;
    const Eigen::Vector3f pa = o + (r - trunc) * dir, pb = o + (r + trunc) * dir;
    const Eigen::Vector3f lo = (pa.cwiseMin(pb) - Eigen::Vector3f::Constant(radius)) / voxel;
    const Eigen::Vector3f hi = (pa.cwiseMax(pb) + Eigen::Vector3f::Constant(radius)) / voxel;
    for (int x = static_cast<int>(std::ceil(lo.x())); x <= static_cast<int>(std::floor(hi.x())); ++x)
      for (int y = static_cast<int>(std::ceil(lo.y())); y <= static_cast<int>(std::floor(hi.y())); ++y)
        for (int z = static_cast<int>(std::ceil(lo.z())); z <= static_cast<int>(std::floor(hi.z())); ++z) {
          const Eigen::Vector3f rel =
              Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * voxel -
              o;
          const float along = rel.dot(dir);
          const float sdf = r - along;
          if (sdf < -trunc || sdf > trunc) continue;
          if ((rel - along * dir).squaredNorm() > radius2) continue;
          const openvdb::Coord ijk(x, y, z);
          const std::uint32_t slot = m.slot_for(ijk & ~openvdb::Int32(7));
          if (fuse_voxel(LeafData(m.slots[slot]), FloatLeaf::coordToOffset(ijk), sdf, opt.points_weight, s,
                         fp, with_color ? rgb : nullptr)) {
            ++res.voxels_updated;
            m.mark_dirty(slot);
          }
        }
  }
  m.points_integrated += res.valid_pixels;
  res.integrated = res.voxels_updated > 0;
  if (!res.integrated) res.status = "no voxel changed";
  return res;
}

TsdfStats TsdfVolume::stats() const {
  const Impl& m = *impl_;
  TsdfStats s;
  s.active_voxels = static_cast<std::int64_t>(m.tsdf->activeVoxelCount());
  s.leaf_count = static_cast<std::int64_t>(m.tsdf->tree().leafCount());
  s.memory_bytes = m.tsdf->memUsage() + m.weight->memUsage() + (m.score ? m.score->memUsage() : 0) +
                   (m.color ? m.color->memUsage() : 0);
  s.frames_integrated = m.frames_integrated;
  s.frames_skipped = m.frames_skipped;
  s.points_integrated = m.points_integrated;
  s.far_field_integrated = m.far_field_integrated;
  if (s.active_voxels > 0) {
    const openvdb::CoordBBox bb = m.tsdf->evalActiveVoxelBoundingBox();
    for (int i = 0; i < 3; ++i) {
      s.bbox_min_m[i] = bb.min()[i] * m.opt.voxel_m;
      s.bbox_max_m[i] = bb.max()[i] * m.opt.voxel_m;
    }
  }
  return s;
}

std::optional<float> TsdfVolume::tsdf_at(const Eigen::Vector3d& p_world) const {
  const Impl& m = *impl_;
  const Eigen::Vector3d q = p_world / m.opt.voxel_m;
  const openvdb::Coord c0(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                          static_cast<int>(std::floor(q.z())));
  auto wacc = m.weight->getConstAccessor();
  auto dacc = m.tsdf->getConstAccessor();
  float v[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        const openvdb::Coord c = c0.offsetBy(i, j, k);
        if (!(wacc.getValue(c) > 0.0f)) return std::nullopt;
        v[i][j][k] = dacc.getValue(c);
      }
  const double fx = q.x() - c0.x(), fy = q.y() - c0.y(), fz = q.z() - c0.z();
  double acc = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        acc += v[i][j][k] * (i ? fx : 1 - fx) * (j ? fy : 1 - fy) * (k ? fz : 1 - fz);
  return static_cast<float>(acc);
}

float TsdfVolume::weight_at(const Eigen::Vector3d& p_world) const {
  const Impl& m = *impl_;
  const Eigen::Vector3d q = p_world / m.opt.voxel_m;
  return m.weight->tree().getValue(openvdb::Coord(static_cast<int>(std::lround(q.x())),
                                                  static_cast<int>(std::lround(q.y())),
                                                  static_cast<int>(std::lround(q.z()))));
}

std::vector<Eigen::Vector3i> TsdfVolume::take_dirty_blocks() {
  Impl& m = *impl_;
  std::vector<Eigen::Vector3i> out;
  out.reserve(m.dirty_list.size());
  for (std::uint32_t s : m.dirty_list) {
    const openvdb::Coord& o = m.slots[s].origin;
    out.emplace_back(o.x(), o.y(), o.z());
    m.dirty_flag[s] = 0;
  }
  m.dirty_list.clear();
  std::sort(out.begin(), out.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  return out;
}

bool TsdfVolume::read_block(const Eigen::Vector3i& origin, float* tsdf, float* weight,
                            std::uint8_t* rgb) const {
  const Impl& m = *impl_;
  const openvdb::Coord o(origin.x(), origin.y(), origin.z());
  const FloatLeaf* d = m.tsdf->tree().probeConstLeaf(o);
  const FloatLeaf* w = m.weight->tree().probeConstLeaf(o);
  if (!d || !w) return false;
  const ColorLeaf* c = m.color ? m.color->tree().probeConstLeaf(o) : nullptr;
  for (openvdb::Index n = 0; n < FloatLeaf::SIZE; ++n) {
    const bool on = w->isValueOn(n);
    tsdf[n] = d->getValue(n);
    weight[n] = on ? w->getValue(n) : 0.0f;
    if (rgb) {
      for (int k = 0; k < 3; ++k) {
        const float v = c ? c->getValue(n)[k] : 0.0f;
        rgb[3 * n + k] = static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
      }
    }
  }
  return true;
}

void TsdfVolume::for_each_voxel(const std::function<void(const Eigen::Vector3i&, float, float)>& fn) const {
  const Impl& m = *impl_;
  auto wacc = m.weight->getConstAccessor();
  for (auto it = m.tsdf->cbeginValueOn(); it; ++it) {
    if (!it.isVoxelValue()) continue;
    const openvdb::Coord c = it.getCoord();
    fn(Eigen::Vector3i(c.x(), c.y(), c.z()), *it, wacc.getValue(c));
  }
}

// --------------------------------------------------------------------------------

namespace {
/// The archive io::File writes (seekable: grid offsets written back), to a stream we own.
class SeekableArchive final : public openvdb::io::Archive {
 public:
  void write_to(std::ostream& os, const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta) const {
    Archive::write(os, grids, /*seekable=*/true, meta);
  }
};
}  // namespace

IoResult TsdfVolume::save(const std::string& path) const {
  const Impl& m = *impl_;
  IoResult r;
  try {
    openvdb::GridPtrVec grids;
    // Colour leaves the file as OpenVDB / Houdini expect it: a Vec3f grid "Cd", RGB in
    // 0-1 (the volume keeps 0-255 while fusing).
    openvdb::Vec3SGrid::Ptr cd;
    if (m.color) {
      cd = m.color->deepCopy();
      openvdb::tools::foreach (cd->beginValueOn(), [](const openvdb::Vec3SGrid::ValueOnIter& it) {
        it.setValue(*it * (1.0f / 255.0f));
      });
      cd->setName("Cd");
      cd->setVectorType(openvdb::VEC_INVARIANT);
    }
    for (openvdb::GridBase::Ptr g :
         std::initializer_list<openvdb::GridBase::Ptr>{m.tsdf, m.weight, m.score, cd}) {
      if (!g) continue;
      g->insertMeta("rgbdflow_voxel_m", openvdb::DoubleMetadata(m.opt.voxel_m));
      g->insertMeta("rgbdflow_truncation_m", openvdb::DoubleMetadata(m.opt.truncation_m));
      g->insertMeta("rgbdflow_mode", openvdb::StringMetadata(fusion_mode_name(m.opt.mode)));
      g->insertMeta("rgbdflow_max_weight", openvdb::FloatMetadata(m.opt.max_weight));
      g->insertMeta("rgbdflow_frames_integrated", openvdb::Int64Metadata(m.frames_integrated));
      grids.push_back(g);
    }
    openvdb::MetaMap file_meta;
    file_meta.insertMeta("creator", openvdb::StringMetadata("rgbdflow vdb_fusion"));
    // io::File::write opens the path itself and never checks the stream (a full
    // disk leaves a truncated file): the same seekable archive goes to an atomic
    // file instead (temporary file, fsync, rename; removed on failure).
    const io::IoResult w = io::write_file_atomic(
        path, [&](std::ostream& os) { SeekableArchive().write_to(os, grids, file_meta); });
    r.ok = w.ok;
    if (!w) r.error = "cannot write '" + path + "': " + w.error;
  } catch (const std::exception& e) {
    r.error = "cannot write '" + path + "': " + e.what();
  }
  return r;
}

std::unique_ptr<TsdfVolume> TsdfVolume::load(const std::string& path, IoResult* result) {
  IoResult local;
  IoResult& r = result ? *result : local;
  r = IoResult{};
  try {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open(/*delayLoad=*/false);
    auto tsdf = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("tsdf"));
    auto weight = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("weight"));
    if (!tsdf || !weight) throw std::runtime_error("no FloatGrids 'tsdf' and 'weight'");
    TsdfOptions opt;
    opt.voxel_m = tsdf->metaValue<double>("rgbdflow_voxel_m");
    opt.truncation_m = tsdf->metaValue<double>("rgbdflow_truncation_m");
    const auto mode = parse_fusion_mode(tsdf->metaValue<std::string>("rgbdflow_mode"));
    if (!mode) throw std::runtime_error("unknown rgbdflow_mode");
    opt.mode = *mode;
    opt.max_weight = tsdf->metaValue<float>("rgbdflow_max_weight");
    const bool cd = file.hasGrid("Cd");  // 0-1; files of older builds: "color", 0-255
    opt.color = cd || file.hasGrid("color");
    auto impl = std::make_unique<Impl>(opt);
    impl->tsdf = tsdf;
    impl->weight = weight;
    if (opt.mode == FusionMode::kWta) {
      impl->score = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("score"));
      if (!impl->score) throw std::runtime_error("wta map without a 'score' grid");
    }
    if (opt.color) {
      impl->color = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid(cd ? "Cd" : "color"));
      if (!impl->color) throw std::runtime_error("colour grid is not a Vec3SGrid");
      if (cd)
        openvdb::tools::foreach (impl->color->beginValueOn(), [](const openvdb::Vec3SGrid::ValueOnIter& it) {
          it.setValue(*it * 255.0f);
        });
      impl->color->setName("color");
    }
    impl->frames_integrated = tsdf->metaValue<std::int64_t>("rgbdflow_frames_integrated");
    file.close();
    impl->rebuild_slots();
    r.ok = true;
    return std::unique_ptr<TsdfVolume>(new TsdfVolume(std::move(impl)));
  } catch (const std::exception& e) {
    r.error = "cannot read '" + path + "': " + e.what();
    return nullptr;
  }
}

}  // namespace rgbdflow::vdb
