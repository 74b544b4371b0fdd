// TsdfVolume: mesh extraction (openvdb::tools::volumeToMesh) and the ray-cast preview.
#include <algorithm>
#include <cmath>
#include <limits>

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "rgbdflow/tsdf/tsdf_volume.hpp"
#include "tsdf_volume_internal.hpp"

namespace rgbdflow::vdb {

namespace {

/// True when the cell (voxel floor(q) .. floor(q) + 1) holding index-space point q
/// has eight observed corners (weight > min_weight).
template <class Accessor>
bool cell_observed(Accessor& acc, const openvdb::Vec3d& q, float min_weight) {
  const openvdb::Coord c0(static_cast<int>(std::floor(q[0])), static_cast<int>(std::floor(q[1])),
                          static_cast<int>(std::floor(q[2])));
  for (int k = 0; k < 8; ++k) {
    float w = 0;
    if (!acc.probeValue(c0.offsetBy(k & 1, (k >> 1) & 1, (k >> 2) & 1), w) || !(w > min_weight)) return false;
  }
  return true;
}

std::array<std::uint8_t, 3> to_rgb8(const openvdb::Vec3s& c) {
  auto q = [](float v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); };
  return {q(c[0]), q(c[1]), q(c[2])};
}

}  // namespace

Mesh TsdfVolume::extract_mesh(const MeshOptions& options) const {
  const Impl& m = *impl_;
  Mesh mesh;
  if (m.tsdf->activeVoxelCount() == 0) return mesh;
  // The free function, not the VolumeToMesh class: libopenvdb instantiates it for
  // FloatGrid (OPENVDB_USE_EXPLICIT_INSTANTIATION), so this file does not compile the
  // mesher's templates again.
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*m.tsdf, points, tris, quads, 0.0, options.adaptivity);

  // Unobserved voxels hold the background +trunc: where the observed band behind a
  // surface (-trunc) or the edge of the seen region meets never-seen space,
  // volumeToMesh puts false surfaces. Keep only vertices whose cell has eight
  // observed corners, and the polygons made of such vertices.
  const std::size_t n_points = points.size();
  const openvdb::math::Transform& xf = m.weight->transform();
  std::vector<int> remap(n_points, -1);
  std::vector<std::uint8_t> keep(n_points, 0);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n_points), [&](const tbb::blocked_range<std::size_t>& r) {
        auto acc = m.weight->getConstAccessor();
        for (std::size_t i = r.begin(); i != r.end(); ++i)
          keep[i] =
              cell_observed(acc, xf.worldToIndex(openvdb::Vec3d(points[i])), options.min_weight) ? 1 : 0;
      });
  for (std::size_t i = 0; i < n_points; ++i) {
    if (!keep[i]) continue;
    remap[i] = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(points[i][0], points[i][1], points[i][2]);
  }
  auto add = [&](unsigned a, unsigned b, unsigned c) {
    if (remap[a] < 0 || remap[b] < 0 || remap[c] < 0) return;
    mesh.triangles.emplace_back(remap[a], remap[b], remap[c]);
  };
  // OpenVDB orders polygons clockwise seen from the positive (free-space) side;
  // flip to the usual counter-clockwise front faces.
  for (const openvdb::Vec4I& f : quads) {
    add(f[0], f[2], f[1]);
    add(f[0], f[3], f[2]);
  }
  for (const openvdb::Vec3I& f : tris) add(f[0], f[2], f[1]);
  // drop vertices no kept triangle uses
  std::vector<int> used(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3f> compact;
  for (auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      if (used[t[k]] < 0) {
        used[t[k]] = static_cast<int>(compact.size());
        compact.push_back(mesh.vertices[t[k]]);
      }
      t[k] = used[t[k]];
    }
  mesh.vertices.swap(compact);
  if (m.color) {
    mesh.colors.resize(mesh.vertices.size());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, mesh.vertices.size()),
        [&](const tbb::blocked_range<std::size_t>& r) {
          auto acc = m.color->getConstAccessor();
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Eigen::Vector3f& v = mesh.vertices[i];
            const openvdb::Coord c = xf.worldToIndexNodeCentered(openvdb::Vec3d(v.x(), v.y(), v.z()));
            openvdb::Vec3s col;
            if (!acc.probeValue(c, col)) {
              // nearest voxel never coloured (only free-space observations): try the cell corners
              const openvdb::Vec3d q = xf.worldToIndex(openvdb::Vec3d(v.x(), v.y(), v.z()));
              const openvdb::Coord c0(static_cast<int>(std::floor(q[0])), static_cast<int>(std::floor(q[1])),
                                      static_cast<int>(std::floor(q[2])));
              for (int k = 0; k < 8; ++k)
                if (acc.probeValue(c0.offsetBy(k & 1, (k >> 1) & 1, (k >> 2) & 1), col)) break;
            }
            mesh.colors[i] = to_rgb8(col);
          }
        });
  }
  return mesh;
}

// --------------------------------------------------------------------------------

RenderResult TsdfVolume::render(const RenderOptions& options) const {
  const Impl& m = *impl_;
  RenderResult out;
  out.image = cv::Mat(options.height, options.width, CV_8UC3, cv::Scalar(40, 30, 30));
  const TsdfStats st = stats();
  if (st.active_voxels == 0 || options.width <= 0 || options.height <= 0) return out;

  const double vs = m.opt.voxel_m;
  const Eigen::Vector3d lo = st.bbox_min_m - Eigen::Vector3d::Constant(vs);
  const Eigen::Vector3d hi = st.bbox_max_m + Eigen::Vector3d::Constant(vs);
  const double f = 0.5 * options.height / std::tan(0.5 * options.fov_y_deg * M_PI / 180.0);
  const double cx = 0.5 * (options.width - 1), cy = 0.5 * (options.height - 1);

  Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();
  if (options.T_world_camera) {
    T_wc = *options.T_world_camera;
  } else {
    if (options.view_hint) {
      // Automatic with a hint (e.g. the middle frame's pose): that view, with the
      // preview's (usually wider) field of view.
      T_wc = *options.view_hint;
    } else {
      // Automatic: look along +z at the box centre, backed off so that the bounding
      // sphere fits the narrower field of view.
      const Eigen::Vector3d centre = 0.5 * (lo + hi);
      const double radius = 0.5 * (hi - lo).norm();
      const double half_fov = std::atan(0.5 * std::min(options.width, options.height) / f);
      T_wc.translation() = centre - Eigen::Vector3d::UnitZ() * (radius / std::sin(half_fov));
    }
  }
  out.T_world_camera = T_wc;

  const Eigen::Vector3d eye = T_wc.translation();
  const Eigen::Matrix3d R_wc = T_wc.linear();
  const float trunc = static_cast<float>(m.opt.truncation_m);
  const bool use_color = options.use_color && m.color;
  std::vector<std::int64_t> hits(static_cast<std::size_t>(options.height), 0);

  tbb::parallel_for(tbb::blocked_range<int>(0, options.height, 4), [&](const tbb::blocked_range<int>& rows) {
    auto dacc = m.tsdf->getConstAccessor();
    auto wacc = m.weight->getConstAccessor();
    std::optional<openvdb::Vec3SGrid::ConstAccessor> cacc;
    if (use_color) cacc.emplace(m.color->getConstAccessor());
    // Trilinear TSDF in index space; false where a corner is unobserved.
    auto sample = [&](const Eigen::Vector3d& q, float& value) {
      const openvdb::Coord c0(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                              static_cast<int>(std::floor(q.z())));
      const double fx = q.x() - c0.x(), fy = q.y() - c0.y(), fz = q.z() - c0.z();
      double acc = 0;
      for (int k = 0; k < 8; ++k) {
        const int i = k & 1, j = (k >> 1) & 1, l = (k >> 2) & 1;
        const openvdb::Coord c = c0.offsetBy(i, j, l);
        float w = 0;
        if (!wacc.probeValue(c, w) || !(w > 0)) return false;
        acc += dacc.getValue(c) * (i ? fx : 1 - fx) * (j ? fy : 1 - fy) * (l ? fz : 1 - fz);
      }
      value = static_cast<float>(acc);
      return true;
    };
    for (int v = rows.begin(); v != rows.end(); ++v) {
      auto* px = out.image.ptr<cv::Vec3b>(v);
      for (int u = 0; u < options.width; ++u) {
        const Eigen::Vector3d dir = (R_wc * Eigen::Vector3d((u - cx) / f, (v - cy) / f, 1.0)).normalized();
        // slab test against the map's bounding box
        double t0 = 0, t1 = std::numeric_limits<double>::max();
        for (int a = 0; a < 3; ++a) {
          const double inv = 1.0 / dir[a];
          double ta = (lo[a] - eye[a]) * inv, tb = (hi[a] - eye[a]) * inv;
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t0 >= t1) continue;
        double t = t0, t_prev = -1;
        float v_prev = 0;
        bool hit = false;
        while (t < t1) {
          const Eigen::Vector3d q = (eye + t * dir) / vs;
          const openvdb::Coord c(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())),
                                 static_cast<int>(std::lround(q.z())));
          float w = 0;
          const bool observed = wacc.probeValue(c, w) && w > 0;
          if (!observed) {
            // skip never-allocated space quickly; inside a leaf step one voxel
            t += wacc.probeConstLeaf(c) ? vs : 4 * vs;
            t_prev = -1;
            continue;
          }
          float val = 0;
          if (!sample(q, val)) {
            t += 0.5 * vs;
            t_prev = -1;
            continue;
          }
          if (t_prev >= 0 && v_prev > 0 && val <= 0) {
            // front-face crossing: linear interpolation of the zero between samples
            const double th = t_prev + (t - t_prev) * v_prev / (v_prev - val);
            const Eigen::Vector3d qh = (eye + th * dir) / vs;
            float gx0, gx1, gy0, gy1, gz0, gz1;
            const double h = 0.5;
            if (sample(qh + Eigen::Vector3d(h, 0, 0), gx1) && sample(qh - Eigen::Vector3d(h, 0, 0), gx0) &&
                sample(qh + Eigen::Vector3d(0, h, 0), gy1) && sample(qh - Eigen::Vector3d(0, h, 0), gy0) &&
                sample(qh + Eigen::Vector3d(0, 0, h), gz1) && sample(qh - Eigen::Vector3d(0, 0, h), gz0)) {
              const Eigen::Vector3d n = Eigen::Vector3d(gx1 - gx0, gy1 - gy0, gz1 - gz0).normalized();
              const double shade = 0.25 + 0.75 * std::max(0.0, -n.dot(dir));
              cv::Vec3d base(200, 200, 200);  // BGR
              if (use_color) {
                openvdb::Vec3s col(200, 200, 200);
                const openvdb::Coord ch(static_cast<int>(std::lround(qh.x())),
                                        static_cast<int>(std::lround(qh.y())),
                                        static_cast<int>(std::lround(qh.z())));
                if (cacc->probeValue(ch, col)) base = cv::Vec3d(col[2], col[1], col[0]);
              }
              px[u] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(base[0] * shade),
                                cv::saturate_cast<std::uint8_t>(base[1] * shade),
                                cv::saturate_cast<std::uint8_t>(base[2] * shade));
              hit = true;
            }
            if (hit) break;
          }
          t_prev = t;
          v_prev = val;
          t += std::max(0.5 * vs, 0.5 * static_cast<double>(std::min(std::abs(val), trunc)));
        }
        if (hit) ++hits[static_cast<std::size_t>(v)];
      }
    }
  });
  for (auto h : hits) out.hit_pixels += h;
  return out;
}

}  // namespace rgbdflow::vdb
