// TsdfVolume::raycast: depth and normal maps of the zero level set seen by a pinhole
// camera (the model prediction of KinectFusion's frame-to-model tracking).
//
// Per ray p(z) = eye + z R (x, y, 1) (z: camera depth, index space = world / voxel):
//   1. march: while the nearest voxel holds the truncation (free space), steps of 0.8
//      truncation on that one read; nearer, F(z) the trilinear TSDF and steps of
//      dz = clamp(0.8 F, vs / 2, 0.8 trunc) / |ray|
//      (the projective TSDF over-estimates the distance on oblique surfaces, so a full
//      step could jump the negative band); a step that lands in unobserved space right
//      after a positive sample is halved (the band behind the surface is thin); a ray
//      that leaves a negative band into unobserved space ends (hidden behind it);
//   2. bracket: F(z_a) > 0 >= F(z_b) (a front face), then regula falsi with the
//      Illinois modification on F until the bracket is below 2 % of a voxel — the
//      crossing of the linear interpolant between two far samples is biased wherever
//      F is clamped at the truncation or bends between them;
//   3. normal: the gradient of F at the zero (the trilinear cell's analytic gradient,
//      or central differences half a voxel to each side), rotated into the camera.
// Corners are read from the leaf buffers, each leaf of a cell looked up once.
#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "rgbdflow/tsdf/tsdf_volume.hpp"
#include "tsdf_volume_internal.hpp"

namespace rgbdflow::vdb {

namespace {

/// The internal nodes just above the leaves (16^3 leaves, 128^3 voxels).
using Internal1 = openvdb::FloatTree::RootNodeType::ChildNodeType::ChildNodeType;

/// floor() without the libm call (x86-64 without SSE4.1 has no rounding instruction).
inline int ifloor(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}
inline openvdb::Coord floor_coord(const Eigen::Vector3d& q) {
  return {ifloor(q.x()), ifloor(q.y()), ifloor(q.z())};
}

/// Trilinear samples of the TSDF (and the weight test) for one thread.
class Sampler {
 public:
  Sampler(const openvdb::FloatGrid& tsdf, const openvdb::FloatGrid& weight, float min_weight)
      : dacc_(tsdf.getConstAccessor()), wacc_(weight.getConstAccessor()), min_w_(min_weight) {}

  /// The leaf containing voxel c, or nullptr (never allocated).
  const FloatLeaf* leaf(const openvdb::Coord& c) { return dacc_.probeConstLeaf(c); }
  /// Never-allocated space around c: the 8^3 leaf, or the 128^3 node when it is absent too.
  int empty_box_dim(const openvdb::Coord& c) {
    return dacc_.template probeConstNode<Internal1>(c) ? TsdfVolume::kLeafDim : Internal1::DIM;
  }

  /// The eight corners of the cell at c0; false where one is unobserved. A cell lies in
  /// one leaf unless it crosses a leaf face (c0 & 7 == 7 on that axis): then the leaves
  /// across are looked up once each (at most eight, usually two).
  bool corners(const openvdb::Coord& c0, float v[8]) {
    if (c0 == last_c0_) {  // successive samples of a ray (the zero search) share cells
      std::copy(last_v_, last_v_ + 8, v);
      return last_ok_;
    }
    last_c0_ = c0;
    last_ok_ = fetch(c0, last_v_);
    std::copy(last_v_, last_v_ + 8, v);
    return last_ok_;
  }

 private:
  bool fetch(const openvdb::Coord& c0, float v[8]) {
    if (min_w_ > 0) return corners_weighted(c0, v);
    const int sx = (c0.x() & 7) == 7, sy = (c0.y() & 7) == 7, sz = (c0.z() & 7) == 7;
    const FloatLeaf* leaf[8] = {};
    leaf[0] = dacc_.probeConstLeaf(c0);
    if (leaf[0] == nullptr) return false;
    for (int k = 1; k < 8; ++k) {
      const int i = k & 1, j = (k >> 1) & 1, l = (k >> 2) & 1;
      if ((i && !sx) || (j && !sy) || (l && !sz)) continue;
      leaf[k] = dacc_.probeConstLeaf(c0.offsetBy(i * 8, j * 8, l * 8));
      if (leaf[k] == nullptr) return false;
    }
    const openvdb::Index o = FloatLeaf::coordToOffset(c0);
    for (int c = 0; c < 8; ++c) {
      const int i = c & 1, j = (c >> 1) & 1, l = (c >> 2) & 1;
      const FloatLeaf* d = leaf[(i & sx) | ((j & sy) << 1) | ((l & sz) << 2)];
      // The corner's offset in its leaf: +1 per axis, wrapping to 0 across a face.
      const openvdb::Index x = (((o >> 6) & 7) + i) & 7, y = (((o >> 3) & 7) + j) & 7, z = ((o & 7) + l) & 7;
      const openvdb::Index idx = (x << 6) | (y << 3) | z;
      if (!d->getValueMask().isOn(idx)) return false;  // a TSDF voxel is active exactly when observed
      v[c] = d->buffer().data()[idx];
    }
    return true;
  }

  /// corners() with the weight test (min_weight > 0), through the accessors.
  bool corners_weighted(const openvdb::Coord& c0, float v[8]) {
    for (int c = 0; c < 8; ++c) {
      const openvdb::Coord x = c0.offsetBy(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      if (!dacc_.probeValue(x, v[c])) return false;
      float w = 0;
      if (!wacc_.probeValue(x, w) || !(w > min_w_)) return false;
    }
    return true;
  }

 public:
  /// The TSDF of the voxel nearest to index-space q; false where unobserved.
  bool nearest(const Eigen::Vector3d& q, float& value) {
    const openvdb::Coord c(ifloor(q.x() + 0.5), ifloor(q.y() + 0.5), ifloor(q.z() + 0.5));
    const FloatLeaf* d = dacc_.probeConstLeaf(c);
    if (d == nullptr) return false;
    const openvdb::Index i = FloatLeaf::coordToOffset(c);
    if (!d->getValueMask().isOn(i)) return false;
    if (min_w_ > 0) {
      float w = 0;
      if (!wacc_.probeValue(c, w) || !(w > min_w_)) return false;
    }
    value = d->buffer().data()[i];
    return true;
  }

  /// Trilinear TSDF [m] at index-space q (and the cell's corners and fractions).
  bool sample(const Eigen::Vector3d& q, double& value, float v[8], Eigen::Vector3d& f) {
    const openvdb::Coord c0 = floor_coord(q);
    if (!corners(c0, v)) return false;
    f = Eigen::Vector3d(q.x() - c0.x(), q.y() - c0.y(), q.z() - c0.z());
    const double x00 = v[0] + (v[1] - v[0]) * f.x(), x10 = v[2] + (v[3] - v[2]) * f.x();
    const double x01 = v[4] + (v[5] - v[4]) * f.x(), x11 = v[6] + (v[7] - v[6]) * f.x();
    const double y0 = x00 + (x10 - x00) * f.y(), y1 = x01 + (x11 - x01) * f.y();
    value = y0 + (y1 - y0) * f.z();
    return true;
  }
  bool sample(const Eigen::Vector3d& q, double& value) {
    float v[8];
    Eigen::Vector3d f;
    return sample(q, value, v, f);
  }

 private:
  openvdb::FloatGrid::ConstAccessor dacc_;
  openvdb::FloatGrid::ConstAccessor wacc_;
  float min_w_;
  openvdb::Coord last_c0_{std::numeric_limits<openvdb::Int32>::max()};
  float last_v_[8] = {};
  bool last_ok_ = false;
};

/// Gradient of the trilinear interpolant of one cell (index units) at fractions f.
Eigen::Vector3d cell_gradient(const float v[8], const Eigen::Vector3d& f) {
  const double gx = (1 - f.y()) * (1 - f.z()) * (v[1] - v[0]) + f.y() * (1 - f.z()) * (v[3] - v[2]) +
                    (1 - f.y()) * f.z() * (v[5] - v[4]) + f.y() * f.z() * (v[7] - v[6]);
  const double gy = (1 - f.x()) * (1 - f.z()) * (v[2] - v[0]) + f.x() * (1 - f.z()) * (v[3] - v[1]) +
                    (1 - f.x()) * f.z() * (v[6] - v[4]) + f.x() * f.z() * (v[7] - v[5]);
  const double gz = (1 - f.x()) * (1 - f.y()) * (v[4] - v[0]) + f.x() * (1 - f.y()) * (v[5] - v[1]) +
                    (1 - f.x()) * f.y() * (v[6] - v[2]) + f.x() * f.y() * (v[7] - v[3]);
  return {gx, gy, gz};
}

}  // namespace

RaycastResult TsdfVolume::raycast(const Eigen::Isometry3d& T_world_camera, const PinholeCamera& k,
                                  const RaycastOptions& o) const {
  const Impl& m = *impl_;
  RaycastResult out;
  out.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.normals = cv::Mat(k.height, k.width, CV_32FC3, cv::Scalar(nan, nan, nan));
  if (k.width <= 0 || k.height <= 0 || m.tsdf->activeVoxelCount() == 0) return out;

  const double vs = m.opt.voxel_m;
  const double trunc = m.opt.truncation_m;
  const Eigen::Matrix3d R = T_world_camera.linear();
  const Eigen::Vector3d eye = T_world_camera.translation() / vs;  // index space
  const bool hinted = !o.start_hint.empty() && o.start_hint.type() == CV_32FC1 &&
                      o.start_hint.rows == k.height && o.start_hint.cols == k.width;
  std::vector<std::int64_t> hits(static_cast<std::size_t>(k.height), 0);

  tbb::parallel_for(tbb::blocked_range<int>(0, k.height, 4), [&](const tbb::blocked_range<int>& rows) {
    Sampler s(*m.tsdf, *m.weight, o.min_weight);
    float corners[8];
    Eigen::Vector3d frac;
    for (int v = rows.begin(); v != rows.end(); ++v) {
      float* drow = out.depth.ptr<float>(v);
      cv::Vec3f* nrow = out.normals.ptr<cv::Vec3f>(v);
      const float* hrow = hinted ? o.start_hint.ptr<float>(v) : nullptr;
      for (int u = 0; u < k.width; ++u) {
        double z = o.min_depth_m, z_end = o.max_depth_m;
        if (hrow != nullptr && hrow[u] > 0) {
          z = std::max(z, static_cast<double>(hrow[u]) - o.hint_margin_m);
          z_end = std::min(z_end, static_cast<double>(hrow[u]) + o.hint_margin_m);
        } else if (hinted && o.hinted_only) {
          continue;
        }
        const Eigen::Vector3d d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d d_idx = R * d_cam / vs;  // index units per metre of depth
        const double metres_per_z = d_cam.norm();
        const double min_step = 0.5 * vs / metres_per_z, max_step = 0.8 * trunc / metres_per_z;
        const auto at = [&](double zz) -> Eigen::Vector3d { return eye + zz * d_idx; };

        bool have_prev = false, behind = false;
        double z_prev = 0, f_prev = 0, step = min_step;
        bool hit = false;
        double z_hit = 0;
        while (z <= z_end) {
          const Eigen::Vector3d q = at(z);
          const openvdb::Coord c = floor_coord(q);
          // Far from a surface (the nearest voxel at the truncation): a coarse step of
          // 0.8 truncation on one voxel read, no trilinear sample.
          float fn = 0;
          if (s.leaf(c) != nullptr && s.nearest(q, fn) && fn >= 0.99f * static_cast<float>(trunc)) {
            have_prev = true;
            z_prev = z;
            f_prev = fn;
            step = max_step;
            z += step;
            continue;
          }
          double f = 0;
          const bool observed = s.leaf(c) != nullptr && s.sample(q, f, corners, frac);
          if (!observed) {
            if (have_prev && f_prev > 0 && step > min_step) {
              // Possibly jumped over the thin negative band: retry from the last sample.
              step = std::max(min_step, 0.5 * step);
              z = z_prev + step;
              continue;
            }
            have_prev = false;
            if (behind) break;  // left the negative band of a surface: what follows is hidden
            if (s.leaf(c) == nullptr) {
              // Never-allocated space: jump to where the ray leaves the empty box (the
              // trilinear cell of q starts at floor(q), so the boxes are exact).
              const int dim = s.empty_box_dim(c);
              const openvdb::Coord lo = c & ~(dim - 1);
              double z_exit = std::numeric_limits<double>::max();
              for (int a = 0; a < 3; ++a) {
                const double da = d_idx[a];
                if (std::abs(da) < 1e-12) continue;
                z_exit = std::min(z_exit, ((da > 0 ? lo[a] + dim : lo[a]) - eye[a]) / da);
              }
              z = std::max(z_exit + 1e-4 * vs, z + 1e-6);
            } else {
              z += 2 * min_step;  // unobserved voxels of an allocated leaf
            }
            continue;
          }
          if (have_prev && f_prev > 0 && f <= 0) {
            // Front face bracketed in [z_prev, z]: regula falsi, Illinois modification.
            double za = z_prev, fa = f_prev, zb = z, fb = f, zc = z;
            int side = 0;
            for (int it = 0; it < 12 && (zb - za) * metres_per_z > 0.02 * vs; ++it) {
              zc = (za * fb - zb * fa) / (fb - fa);
              double fc = 0;
              if (!s.sample(at(zc), fc)) break;
              if (fc > 0) {
                za = zc;
                fa = fc;
                if (side == 1) fb *= 0.5;
                side = 1;
              } else {
                zb = zc;
                fb = fc;
                if (side == -1) fa *= 0.5;
                side = -1;
              }
            }
            z_hit = (za * fb - zb * fa) / (fb - fa);
            hit = true;
            break;
          }
          if (f > 0) {
            step = std::clamp(0.8 * f / metres_per_z, min_step, max_step);
            behind = false;
          } else {
            step = 2 * min_step;  // behind a surface (or a back face): walk out of it
            behind = true;
          }
          have_prev = true;
          z_prev = z;
          f_prev = f;
          z += step;
        }
        if (!hit) continue;
        const Eigen::Vector3d qh = at(z_hit);
        double f_hit = 0;
        if (!s.sample(qh, f_hit, corners, frac)) continue;
        Eigen::Vector3d g;
        if (o.normals == RaycastNormals::kCellGradient) {
          g = cell_gradient(corners, frac);
        } else {
          double gx0, gx1, gy0, gy1, gz0, gz1;
          const double h = 0.5;
          if (!s.sample(qh + Eigen::Vector3d(h, 0, 0), gx1) ||
              !s.sample(qh - Eigen::Vector3d(h, 0, 0), gx0) ||
              !s.sample(qh + Eigen::Vector3d(0, h, 0), gy1) ||
              !s.sample(qh - Eigen::Vector3d(0, h, 0), gy0) ||
              !s.sample(qh + Eigen::Vector3d(0, 0, h), gz1) || !s.sample(qh - Eigen::Vector3d(0, 0, h), gz0))
            continue;
          g = Eigen::Vector3d(gx1 - gx0, gy1 - gy0, gz1 - gz0);
        }
        const double gn = g.norm();
        if (!(gn > 0)) continue;
        Eigen::Vector3d n = R.transpose() * (g / gn);  // camera frame
        if (n.dot(d_cam) > 0) n = -n;                  // towards the camera
        drow[u] = static_cast<float>(z_hit);
        nrow[u] = cv::Vec3f(static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()));
        ++hits[static_cast<std::size_t>(v)];
      }
    }
  });
  for (auto h : hits) out.hit_pixels += h;
  return out;
}

}  // namespace rgbdflow::vdb
