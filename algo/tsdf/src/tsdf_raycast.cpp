// TsdfVolume::raycast: depth and normal maps of the zero level set seen by a pinhole
// camera (the model prediction of KinectFusion's frame-to-model tracking).
#include <algorithm>
#include <cmath>
#include <limits>

#include <openvdb/math/Ray.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "rgbdflow/tsdf/tsdf_volume.hpp"
#include "tsdf_volume_internal.hpp"

namespace rgbdflow::vdb {

namespace {
/// The internal nodes just above the leaves (16^3 leaves, 128^3 voxels).
using Internal1 = openvdb::FloatTree::RootNodeType::ChildNodeType::ChildNodeType;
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
  const Eigen::Vector3d eye_idx = T_world_camera.translation() / vs;  // index space
  const float min_w = o.min_weight;
  const bool check_weight = min_w > 0.0f;
  const bool hinted = !o.start_hint.empty() && o.start_hint.type() == CV_32FC1 &&
                      o.start_hint.rows == k.height && o.start_hint.cols == k.width;
  std::vector<std::int64_t> hits(static_cast<std::size_t>(k.height), 0);

  tbb::parallel_for(tbb::blocked_range<int>(0, k.height, 8), [&](const tbb::blocked_range<int>& rows) {
    auto dacc = m.tsdf->getConstAccessor();
    auto wacc = m.weight->getConstAccessor();
    // Trilinear TSDF [m] at index-space q; false where a corner is unobserved.
    auto sample = [&](const Eigen::Vector3d& q, double& value) {
      const openvdb::Coord c0(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                              static_cast<int>(std::floor(q.z())));
      const double fx = q.x() - c0.x(), fy = q.y() - c0.y(), fz = q.z() - c0.z();
      double acc = 0;
      for (int c = 0; c < 8; ++c) {
        const int i = c & 1, j = (c >> 1) & 1, l = (c >> 2) & 1;
        const openvdb::Coord x = c0.offsetBy(i, j, l);
        float d = 0;
        if (check_weight) {
          float w = 0;
          if (!wacc.probeValue(x, w) || !(w > min_w)) return false;
          d = dacc.getValue(x);
        } else if (!dacc.probeValue(x, d)) {
          return false;  // a TSDF voxel is active exactly when observed (weight > 0)
        }
        acc += static_cast<double>(d) * (i ? fx : 1 - fx) * (j ? fy : 1 - fy) * (l ? fz : 1 - fz);
      }
      value = acc;
      return true;
    };
    for (int v = rows.begin(); v != rows.end(); ++v) {
      float* drow = out.depth.ptr<float>(v);
      cv::Vec3f* nrow = out.normals.ptr<cv::Vec3f>(v);
      const float* hrow = hinted ? o.start_hint.ptr<float>(v) : nullptr;
      for (int u = 0; u < k.width; ++u) {
        // p(z) = eye + z R (x, y, 1): the ray parametrised by camera depth z.
        const Eigen::Vector3d d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d d_idx = R * d_cam / vs;  // index units per metre of depth
        const double metres_per_z = d_cam.norm();
        const openvdb::math::Ray<double> ray(openvdb::Vec3d(eye_idx.x(), eye_idx.y(), eye_idx.z()),
                                             openvdb::Vec3d(d_idx.x(), d_idx.y(), d_idx.z()), o.min_depth_m,
                                             o.max_depth_m);
        if (hinted && o.hinted_only && !(hrow[u] > 0)) continue;
        double z = ray.t0();
        if (hrow && hrow[u] > 0) z = std::max(z, static_cast<double>(hrow[u]) - o.hint_margin_m);
        double z_prev = -1, v_prev = 0;
        while (z < ray.t1()) {
          const openvdb::Vec3d qv = ray(z);
          const Eigen::Vector3d q(qv[0], qv[1], qv[2]);
          const openvdb::Coord c(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                                 static_cast<int>(std::floor(q.z())));
          if (!wacc.probeConstLeaf(c)) {
            // Never-allocated space: jump to where the ray leaves the empty box, the
            // 128^3 internal node when it is absent, else the 8^3 leaf (the trilinear
            // cell of q starts at floor(q), so the boxes are exact).
            const int dim =
                wacc.template probeConstNode<Internal1>(c) ? TsdfVolume::kLeafDim : Internal1::DIM;
            const openvdb::Coord lo = c & ~(dim - 1);
            double z_exit = std::numeric_limits<double>::max();
            for (int a = 0; a < 3; ++a) {
              const double da = d_idx[a];
              if (std::abs(da) < 1e-12) continue;
              const double bound = da > 0 ? lo[a] + dim : lo[a];
              z_exit = std::min(z_exit, (bound - eye_idx[a]) / da);
            }
            z = std::max(z_exit, z) + 1e-4 * vs;
            z_prev = -1;
            continue;
          }
          // Far from any surface the nearest voxel is enough (2 lookups instead of 16).
          {
            const openvdb::Coord cn(static_cast<int>(std::lround(q.x())),
                                    static_cast<int>(std::lround(q.y())),
                                    static_cast<int>(std::lround(q.z())));
            float vnf = 0, w = 0;
            const bool observed = check_weight
                                      ? wacc.probeValue(cn, w) && w > min_w && dacc.probeValue(cn, vnf)
                                      : dacc.probeValue(cn, vnf);
            if (observed) {
              const double vn = vnf;
              if (vn > 3 * vs) {
                z_prev = z;
                v_prev = vn;
                z += 0.8 * (vn - vs) / metres_per_z;
                continue;
              }
            }
          }
          double val = 0;
          if (!sample(q, val)) {
            z += 0.5 * vs / metres_per_z;
            z_prev = -1;
            continue;
          }
          if (z_prev >= 0 && v_prev > 0 && val <= 0) {
            // front-face crossing: linear interpolation of the zero between samples
            const double zh = z_prev + (z - z_prev) * v_prev / (v_prev - val);
            const openvdb::Vec3d qhv = ray(zh);
            const Eigen::Vector3d qh(qhv[0], qhv[1], qhv[2]);
            double gx0, gx1, gy0, gy1, gz0, gz1;
            const double h = 0.5;
            if (sample(qh + Eigen::Vector3d(h, 0, 0), gx1) && sample(qh - Eigen::Vector3d(h, 0, 0), gx0) &&
                sample(qh + Eigen::Vector3d(0, h, 0), gy1) && sample(qh - Eigen::Vector3d(0, h, 0), gy0) &&
                sample(qh + Eigen::Vector3d(0, 0, h), gz1) && sample(qh - Eigen::Vector3d(0, 0, h), gz0)) {
              const Eigen::Vector3d g(gx1 - gx0, gy1 - gy0, gz1 - gz0);
              const double gn = g.norm();
              if (gn > 0) {
                Eigen::Vector3d n = R.transpose() * (g / gn);  // camera frame
                if (n.dot(d_cam) > 0) n = -n;                  // towards the camera
                drow[u] = static_cast<float>(zh);
                nrow[u] = cv::Vec3f(static_cast<float>(n.x()), static_cast<float>(n.y()),
                                    static_cast<float>(n.z()));
                ++hits[static_cast<std::size_t>(v)];
              }
            }
            break;
          }
          z_prev = z;
          v_prev = val;
          // Sphere tracing: |TSDF| bounds the distance to the surface (below trunc).
          const double step_m = std::max(0.75 * vs, 0.8 * std::min(std::abs(val), trunc));
          z += step_m / metres_per_z;
        }
      }
    }
  });
  for (auto h : hits) out.hit_pixels += h;
  return out;
}

}  // namespace rgbdflow::vdb
