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

  // The zero level set by raycast() (the tracker's ray-caster: empty leaves and internal
  // nodes skipped, regula falsi at the crossing), over the camera depths the map's box spans.
  PinholeCamera k;
  k.width = options.width;
  k.height = options.height;
  k.fx = k.fy = f;
  k.cx = cx;
  k.cy = cy;
  RaycastOptions ro;
  ro.normals = RaycastNormals::kCentralDifference;
  double z_lo = std::numeric_limits<double>::max(), z_hi = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                                 (c & 4) ? hi.z() : lo.z());
    const double z = (T_wc.inverse() * corner).z();
    z_lo = std::min(z_lo, z);
    z_hi = std::max(z_hi, z);
  }
  if (!(z_hi > 0)) return out;  // the map is behind the camera
  ro.min_depth_m = std::max(1e-3, z_lo);
  ro.max_depth_m = z_hi;
  const RaycastResult cast = raycast(T_wc, k, ro);
  out.hit_pixels = cast.hit_pixels;
  const bool use_color = options.use_color && m.color;
  tbb::parallel_for(tbb::blocked_range<int>(0, options.height, 16), [&](const tbb::blocked_range<int>& rows) {
    std::optional<openvdb::Vec3SGrid::ConstAccessor> cacc;
    if (use_color) cacc.emplace(m.color->getConstAccessor());
    for (int v = rows.begin(); v != rows.end(); ++v) {
      const float* depth = cast.depth.ptr<float>(v);
      const cv::Vec3f* normal = cast.normals.ptr<cv::Vec3f>(v);
      auto* px = out.image.ptr<cv::Vec3b>(v);
      for (int u = 0; u < options.width; ++u) {
        if (!(depth[u] > 0)) continue;
        const Eigen::Vector3d ray((u - cx) / f, (v - cy) / f, 1.0);
        const Eigen::Vector3d n(normal[u][0], normal[u][1], normal[u][2]);  // camera frame, towards it
        const double shade = 0.25 + 0.75 * std::max(0.0, -n.dot(ray.normalized()));
        cv::Vec3d base(200, 200, 200);  // BGR
        if (use_color) {
          const Eigen::Vector3d p = (T_wc * (static_cast<double>(depth[u]) * ray)) / vs;
          openvdb::Vec3s col(200, 200, 200);
          const openvdb::Coord c(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())),
                                 static_cast<int>(std::lround(p.z())));
          if (cacc->probeValue(c, col)) base = cv::Vec3d(col[2], col[1], col[0]);
        }
        px[u] = cv::Vec3b(cv::saturate_cast<std::uint8_t>(base[0] * shade),
                          cv::saturate_cast<std::uint8_t>(base[1] * shade),
                          cv::saturate_cast<std::uint8_t>(base[2] * shade));
      }
    }
  });
  return out;
}

}  // namespace rgbdflow::vdb
