// AHC plane extraction (Feng, Taguchi & Kamat, ICRA 2014) with RANSAC + least-squares
// refinement. See plane_extraction.hpp for the stages.
#include "rgbdflow/planes/plane_extraction.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <queue>
#include <random>
#include <utility>

#include <Eigen/Geometry>

#include "rgbdflow/planes/plane_fit.hpp"

namespace rgbdflow::planes {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Node {
  Moments m;
  PlaneFitResult fit;
  std::vector<int> nbrs;
  std::vector<int> cells;
  bool alive = true;
};

void replace_neighbour(std::vector<int>& nbrs, int a, int b, int w) {
  bool have = false;
  std::size_t j = 0;
  for (std::size_t i = 0; i < nbrs.size(); ++i) {
    int x = nbrs[i];
    if (x == a || x == b) {
      if (have) continue;
      x = w;
    }
    if (x == w) have = true;
    nbrs[j++] = x;
  }
  nbrs.resize(j);
}

}  // namespace

ExtractResult extract_planes(const cv::Mat& depth, const PinholeCamera& cam, const ExtractOptions& o) {
  CV_Assert(depth.type() == CV_32FC1 && o.block_px >= 2);
  ExtractResult res;
  const auto t0 = Clock::now();
  const int W = depth.cols, H = depth.rows;
  const int B = o.block_px;
  const int bw = (W + B - 1) / B, bh = (H + B - 1) / B;
  res.blocks_total = bw * bh;
  res.labels = cv::Mat::zeros(H, W, CV_16UC1);

  auto T = [&](double z) { return o.rms_c0_m + o.rms_c2 * z * z; };       // RMS threshold [m]
  auto jump = [&](double z) { return o.jump_c0_m + o.jump_c2 * z * z; };  // discontinuity [m]

  // Organised point cloud; z = 0 marks missing.
  std::vector<float> rx(W), ry(H);
  for (int u = 0; u < W; ++u) rx[u] = static_cast<float>((u - cam.cx) / cam.fx);
  for (int v = 0; v < H; ++v) ry[v] = static_cast<float>((v - cam.cy) / cam.fy);
  std::vector<Eigen::Vector3f> pts(static_cast<std::size_t>(W) * H);
  const float zmin = static_cast<float>(o.depth_min_m), zmax = static_cast<float>(o.depth_max_m);
  std::int64_t valid = 0;
  for (int v = 0; v < H; ++v) {
    const float* row = depth.ptr<float>(v);
    Eigen::Vector3f* p = &pts[static_cast<std::size_t>(v) * W];
    for (int u = 0; u < W; ++u) {
      const float z = row[u];
      if (z >= zmin && z <= zmax) {  // false for NaN
        p[u] = {rx[u] * z, ry[v] * z, z};
        ++valid;
      } else {
        p[u] = Eigen::Vector3f::Zero();
      }
    }
  }
  if (valid == 0) {
    res.status = "no valid depth";
    return res;
  }

  // 1. Block graph.
  std::vector<Node> nodes;
  nodes.reserve(static_cast<std::size_t>(res.blocks_total) * 2);
  std::vector<int> block_node(res.blocks_total, -1);
  for (int by = 0; by < bh; ++by) {
    for (int bx = 0; bx < bw; ++bx) {
      const int u0 = bx * B, v0 = by * B, u1 = std::min(W, u0 + B), v1 = std::min(H, v0 + B);
      const int count = (u1 - u0) * (v1 - v0);
      const int max_missing = static_cast<int>(o.max_missing_share * count);
      int missing = 0;
      bool broken = false;
      Moments m;
      bool have_ref = false;
      for (int v = v0; v < v1 && !broken; ++v) {
        const Eigen::Vector3f* row = &pts[static_cast<std::size_t>(v) * W];
        const Eigen::Vector3f* below = v + 1 < v1 ? row + W : nullptr;
        for (int u = u0; u < u1; ++u) {
          const Eigen::Vector3f& p = row[u];
          if (p.z() == 0) {
            if (++missing > max_missing) {
              broken = true;
              break;
            }
            continue;
          }
          const double jz = jump(p.z());
          if (u + 1 < u1 && row[u + 1].z() != 0 && std::abs(row[u + 1].z() - p.z()) > jz) broken = true;
          if (below && below[u].z() != 0 && std::abs(below[u].z() - p.z()) > jz) broken = true;
          if (broken) break;
          if (!have_ref) {
            m.ref = p.cast<double>();
            have_ref = true;
          }
          m.add(p.x(), p.y(), p.z());
        }
      }
      if (broken || m.n < 3) continue;
      PlaneFitResult f = fit_plane(m);
      const double t = T(f.centroid.z());
      if (f.mse_m2 > t * t || f.second_m2 < 1e-12) continue;
      block_node[by * bw + bx] = static_cast<int>(nodes.size());
      Node n;
      n.m = m;
      n.fit = f;
      n.cells.push_back(by * bw + bx);
      nodes.push_back(std::move(n));
    }
  }
  res.blocks_planar = static_cast<int>(nodes.size());
  for (int by = 0; by < bh; ++by) {
    for (int bx = 0; bx < bw; ++bx) {
      const int a = block_node[by * bw + bx];
      if (a < 0) continue;
      if (bx + 1 < bw) {
        const int b = block_node[by * bw + bx + 1];
        if (b >= 0) nodes[a].nbrs.push_back(b), nodes[b].nbrs.push_back(a);
      }
      if (by + 1 < bh) {
        const int b = block_node[(by + 1) * bw + bx];
        if (b >= 0) nodes[a].nbrs.push_back(b), nodes[b].nbrs.push_back(a);
      }
    }
  }
  res.ms_blocks = ms_since(t0);

  // 2. Agglomerative clustering.
  const auto t1 = Clock::now();
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  for (int i = 0; i < static_cast<int>(nodes.size()); ++i) heap.push({nodes[i].fit.mse_m2, i});
  std::vector<int> clusters;                                  // node ids of extracted planes
  std::vector<std::uint32_t> stamp(2 * nodes.size() + 1, 0);  // neighbour-set union marks
  std::uint32_t stamp_now = 0;
  while (!heap.empty()) {
    const int v = heap.top().second;
    heap.pop();
    if (!nodes[v].alive) continue;
    int best = -1;
    double best_mse = 0;
    Moments best_m;
    for (int u : nodes[v].nbrs) {
      Moments mm = nodes[v].m;
      mm.merge(nodes[u].m);
      const double mse = fit_mse(mm);
      if (best < 0 || mse < best_mse) best = u, best_mse = mse, best_m = mm;
    }
    const double t = best >= 0 ? T(best_m.mean().z()) : 0.0;
    if (best < 0 || best_mse > t * t) {
      // No acceptable merge: v is a plane when large enough; it leaves the graph.
      nodes[v].alive = false;
      for (int u : nodes[v].nbrs) {
        auto& nb = nodes[u].nbrs;
        nb.erase(std::remove(nb.begin(), nb.end(), v), nb.end());
      }
      if (static_cast<int>(nodes[v].cells.size()) >= o.min_blocks) clusters.push_back(v);
      continue;
    }
    // Merge v and best into a new node w.
    const int w = static_cast<int>(nodes.size());
    Node n;
    n.m = best_m;
    n.fit.mse_m2 = best_mse;  // the full fit is only needed for the extracted planes
    Node& a = nodes[v];
    Node& b = nodes[best];
    const bool a_larger = a.cells.size() >= b.cells.size();
    n.cells = std::move(a_larger ? a.cells : b.cells);
    const auto& small = a_larger ? b.cells : a.cells;
    n.cells.insert(n.cells.end(), small.begin(), small.end());
    ++stamp_now;
    for (int x : a.nbrs)
      if (x != best) n.nbrs.push_back(x), stamp[x] = stamp_now;
    for (int x : b.nbrs)
      if (x != v && stamp[x] != stamp_now) n.nbrs.push_back(x);
    a.alive = b.alive = false;
    const int bid = best;
    for (int x : n.nbrs) replace_neighbour(nodes[x].nbrs, v, bid, w);
    nodes.push_back(std::move(n));  // invalidates a, b
    heap.push({nodes[w].fit.mse_m2, w});
    ++res.merges;
  }
  res.ms_ahc = ms_since(t1);

  // 3. Pixel refinement on the block labels.
  const auto t2 = Clock::now();
  const int K = static_cast<int>(clusters.size());
  std::vector<std::uint16_t> block_label(res.blocks_total, 0);
  std::vector<Eigen::Vector3d> pn(K);
  std::vector<double> pd(K);
  for (int k = 0; k < K; ++k) {
    for (int c : nodes[clusters[k]].cells) block_label[c] = static_cast<std::uint16_t>(k + 1);
    nodes[clusters[k]].fit = fit_plane(nodes[clusters[k]].m);
    pn[k] = nodes[clusters[k]].fit.normal;
    pd[k] = nodes[clusters[k]].fit.d;
  }
  const double refine_k = o.refine_k;
  // Inlier distance of plane k at depth z: refine_k T(z), or tighter once the plane's
  // robust residual scale is known: max(min_inlier_m, 3 sigma T(z) / T(z_centroid)).
  std::vector<double> scale(K, refine_k);  // tau = min(refine_k, scale_k) T(z), floored
  std::vector<Moments> mom(K);
  for (int k = 0; k < K; ++k) mom[k].ref = nodes[clusters[k]].fit.centroid;
  // Assigns each pixel of the blocks near a plane to the closest adjacent plane and
  // accumulates the moments of every plane's pixels.
  auto assign_pixels = [&]() {
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d ref = mom[k].ref;
      mom[k] = Moments();
      mom[k].ref = ref;
    }
    for (int by = 0; by < bh; ++by) {
      for (int bx = 0; bx < bw; ++bx) {
        std::uint16_t cand[9];
        int nc = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = bx + dx, y = by + dy;
            if (x < 0 || y < 0 || x >= bw || y >= bh) continue;
            const std::uint16_t l = block_label[y * bw + x];
            if (l != 0 && std::find(cand, cand + nc, l) == cand + nc) cand[nc++] = l;
          }
        if (nc == 0) continue;
        double cn[9][4], cs[9];
        for (int i = 0; i < nc; ++i) {
          const int k = cand[i] - 1;
          cn[i][0] = pn[k].x(), cn[i][1] = pn[k].y(), cn[i][2] = pn[k].z(), cn[i][3] = pd[k];
          cs[i] = std::min(refine_k, scale[k]);
        }
        const int u0 = bx * B, v0 = by * B, u1 = std::min(W, u0 + B), v1 = std::min(H, v0 + B);
        for (int v = v0; v < v1; ++v) {
          const Eigen::Vector3f* row = &pts[static_cast<std::size_t>(v) * W];
          std::uint16_t* lab = res.labels.ptr<std::uint16_t>(v);
          for (int u = u0; u < u1; ++u) {
            lab[u] = 0;
            const Eigen::Vector3f& pf = row[u];
            if (pf.z() == 0) continue;
            const double x = pf.x(), y = pf.y(), z = pf.z();
            const double tz = T(z);
            double best = 1e300;
            int bi = -1;
            for (int i = 0; i < nc; ++i) {
              const double e = std::abs(cn[i][0] * x + cn[i][1] * y + cn[i][2] * z + cn[i][3]);
              const double tau = std::min(refine_k * tz, std::max(o.min_inlier_m, cs[i] * tz));
              if (e < best && e < tau) best = e, bi = i;
            }
            if (bi >= 0) {
              lab[u] = cand[bi];
              mom[cand[bi] - 1].add(x, y, z);
            }
          }
        }
      }
    }
  };
  assign_pixels();

  // 4. Per plane: least squares on the assigned pixels, RANSAC check on a subsample,
  // robust scale, re-assignment to the refined planes; final fit and statistics.
  std::mt19937_64 rng(o.seed);
  for (int pass = 0; pass < o.refine_passes; ++pass) {
    for (int k = 0; k < K; ++k) {
      PlaneFitResult f = fit_plane(mom[k]);
      if (!f.ok) continue;
      pn[k] = f.normal;
      pd[k] = f.d;
      if (mom[k].n < 3) continue;
      // Subsample of this plane's pixels (strided over its blocks' pixels).
      std::vector<Eigen::Vector3d> sub;
      const int want = std::max(3, o.ransac_samples);
      const double stride = std::max(1.0, mom[k].n / want);
      double next = 0;
      std::int64_t seen = 0;
      for (int c : nodes[clusters[k]].cells) {
        const int bx = c % bw, by = c / bw;
        for (int v = by * B; v < std::min(H, by * B + B); ++v)
          for (int u = bx * B; u < std::min(W, bx * B + B); ++u)
            if (res.labels.at<std::uint16_t>(v, u) == k + 1) {
              if (seen++ >= next) {
                sub.push_back(pts[static_cast<std::size_t>(v) * W + u].cast<double>());
                next += stride;
              }
            }
      }
      if (sub.size() < 3) continue;
      auto score = [&](const Eigen::Vector3d& n, double d) {
        int in = 0;
        for (const auto& p : sub) in += std::abs(n.dot(p) + d) < refine_k * T(p.z()) ? 1 : 0;
        return in;
      };
      const int ls_in = score(pn[k], pd[k]);
      // A hypothesis replaces the least-squares plane only with clearly more inliers:
      // on clean data the 3-point planes are noisier than the least-squares fit.
      int best_in = ls_in + std::max(1, static_cast<int>(o.ransac_margin * ls_in));
      Eigen::Vector3d bn = pn[k];
      double bd = pd[k];
      std::uniform_int_distribution<std::size_t> pick(0, sub.size() - 1);
      for (int it = 0; pass == 0 && it < o.ransac_iterations; ++it) {
        const Eigen::Vector3d& a = sub[pick(rng)];
        const Eigen::Vector3d& b = sub[pick(rng)];
        const Eigen::Vector3d& c = sub[pick(rng)];
        Eigen::Vector3d n = (b - a).cross(c - a);
        if (n.norm() < 1e-9) continue;
        n.normalize();
        const double d = -n.dot(a);
        const int in = score(n, d);
        if (in > best_in) best_in = in, bn = n, bd = d;
      }
      if (bn.dot(pn[k]) < 0) bn = -bn, bd = -bd;
      pn[k] = bn;
      pd[k] = bd;
      // Robust residual scale (MAD) of the subsample about the chosen plane.
      std::vector<double> res_abs;
      res_abs.reserve(sub.size());
      double zs = 0;
      for (const auto& p : sub) res_abs.push_back(std::abs(bn.dot(p) + bd)), zs += p.z();
      std::nth_element(res_abs.begin(), res_abs.begin() + res_abs.size() / 2, res_abs.end());
      const double sigma = 1.4826 * res_abs[res_abs.size() / 2];
      scale[k] = 3.0 * sigma / T(zs / static_cast<double>(sub.size()));
    }
    // Re-assignment against the refined planes (blocks keep their AHC labels as the
    // candidate sets); a further pass refits and tightens once more.
    assign_pixels();
  }
  std::vector<ExtractedPlane> out(K);
  std::vector<double> sq(K, 0.0), area(K, 0.0);
  for (int k = 0; k < K; ++k) {
    const PlaneFitResult f = fit_plane(mom[k]);
    out[k].normal = f.normal;
    out[k].d = f.d;
    out[k].centroid = f.centroid;
    out[k].inliers = static_cast<std::int64_t>(mom[k].n);
    out[k].blocks = static_cast<int>(nodes[clusters[k]].cells.size());
  }
  const double pix_area = 1.0 / (cam.fx * cam.fy);
  const int ss = std::max(1, o.sample_stride_px);
  for (int v = 0; v < H; ++v) {
    const std::uint16_t* lab = res.labels.ptr<std::uint16_t>(v);
    const Eigen::Vector3f* row = &pts[static_cast<std::size_t>(v) * W];
    for (int u = 0; u < W; ++u) {
      if (!lab[u]) continue;
      const int k = lab[u] - 1;
      const Eigen::Vector3d p = row[u].cast<double>();
      const double e = out[k].normal.dot(p) + out[k].d;
      sq[k] += e * e;
      const double cosang = std::max(0.05, std::abs(out[k].normal.dot(p)) / p.norm());
      area[k] += p.z() * p.z() * pix_area / cosang;
      if (u % ss == 0 && v % ss == 0) out[k].samples.push_back(row[u]);
    }
  }
  std::vector<int> order;
  for (int k = 0; k < K; ++k) {
    out[k].rms_m = out[k].inliers > 0 ? std::sqrt(sq[k] / out[k].inliers) : 0.0;
    out[k].area_m2 = area[k];
    if (out[k].inliers >= o.min_inliers) order.push_back(k);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return out[a].inliers > out[b].inliers; });
  std::vector<std::uint16_t> remap(K + 1, 0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    remap[order[i] + 1] = static_cast<std::uint16_t>(i + 1);
    res.planes.push_back(std::move(out[order[i]]));
  }
  for (int v = 0; v < H; ++v) {
    std::uint16_t* lab = res.labels.ptr<std::uint16_t>(v);
    for (int u = 0; u < W; ++u) lab[u] = remap[lab[u]];
  }
  res.ms_refine = ms_since(t2);
  if (res.planes.empty()) res.status = "no plane found";
  return res;
}

Planes frame_planes(const RgbdFrame& frame, const ExtractOptions& options, std::string* status) {
  ExtractResult r = extract_planes(frame.depth, frame.depth_camera, options);
  if (status) *status = r.status;
  Planes out;
  out.labels = r.labels;
  out.camera = frame.depth_camera;
  out.sample_stride_px = options.sample_stride_px;
  out.stamp_s = frame.stamp_s;
  out.index = frame.index;
  for (std::size_t k = 0; k < r.planes.size(); ++k) {
    auto& e = r.planes[k];
    out.planes.push_back({e.normal, e.d, e.centroid, static_cast<int>(k + 1), e.inliers, e.area_m2, e.rms_m,
                          std::move(e.samples)});
  }
  return out;
}

}  // namespace rgbdflow::planes
