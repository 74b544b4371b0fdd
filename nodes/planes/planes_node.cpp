// planes: plane extraction from the organised depth point cloud by agglomerative
// hierarchical clustering (Feng, Taguchi & Kamat, ICRA 2014: block graph of
// block_px cells, min-heap merging by plane-fit MSE, pixel-wise refinement), then a
// RANSAC + least-squares refinement per plane.
//
// Inputs:  frame   RgbdFrame  depth CV_32F [m] (0 = missing) and the depth intrinsics
// Outputs: planes  Planes     per plane n, d (n . p + d = 0, depth camera frame, n towards
//                             the camera), centroid, inliers, area [m^2], RMS [m], samples;
//                             label image CV_16U (0 = none, k = planes[k - 1])
// Params:  block_px           int     10      AHC cell side [px]
//          depth_min_m/max_m  double  0.1/4.0 depth range used [m]
//          rms_c0_m, rms_c2   double  0.004, 0.0016  plane RMS threshold T(z) = c0 + c2 z^2 [m]
//          jump_c0_m, jump_c2 double  0.02, 0.01     depth discontinuity c0 + c2 z^2 [m]
//          max_missing_share  double  0       a cell with more missing depth is not planar
//          min_blocks         int     8       cells of a plane
//          min_inliers        int     800     pixels of a plane
//          refine_k           double  2.5     pixel inlier distance = refine_k T(z)
//          ransac_iterations  int     30      per plane (0: least squares only)
//          sample_stride_px   int     4       Plane::samples grid
// Threading: stateless (may run as `parallel: N`); ~10 ms per 640x480 frame on one core.
//
//   planes:
//     type: planes
//     inputs: { frame: camera.frame }
//     params: { block_px: 10, min_inliers: 1500 }
//
// Implements the AHC of Feng et al. (Alg. 1-3) with T_MSE = (sigma z^2 + eps)^2.
#include <memory>

#include "planes/algo/plane_extraction.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class PlanesNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame (depth is used)"};
  static constexpr Output<Planes> kPlanes{"planes", "planes of the depth frame + label image"};

  static void describe(NodeSpec& s) {
    s.doc("Extracts planes from the depth image (AHC, Feng et al. 2014) with RANSAC refinement.")
        .traits(kStateless);
    s.input(kFrame).output(kPlanes);
    s.param("block_px", 10, "AHC cell side").range(2, 64).unit("px");
    s.param("depth_min_m", 0.1, "nearer depth is ignored").min(0).unit("m");
    s.param("depth_max_m", 4.0, "farther depth is ignored").min(0).unit("m");
    s.param("rms_c0_m", 0.004, "plane RMS threshold T(z) = c0 + c2 z^2: c0").min(0).unit("m");
    s.param("rms_c2", 0.0016, "T(z): c2").min(0).unit("1/m");
    s.param("jump_c0_m", 0.02, "depth discontinuity c0 + c2 z^2: c0").min(0).unit("m");
    s.param("jump_c2", 0.01, "depth discontinuity: c2").min(0).unit("1/m");
    s.param("max_missing_share", 0.0, "cells with a larger share of missing depth are rejected")
        .range(0, 0.99);
    s.param("min_blocks", 8, "cells a plane needs").min(1);
    s.param("min_inliers", 800, "pixels a plane needs").min(3);
    s.param("refine_k", 2.5, "pixel inlier distance = refine_k T(z)").range(0.1, 20);
    s.param("ransac_iterations", 30, "RANSAC hypotheses per plane; 0: least squares only").min(0);
    s.param("sample_stride_px", 4, "plane samples: every n-th pixel in both directions")
        .range(1, 64)
        .unit("px");
  }

  explicit PlanesNode(const NodeConfig& c) {
    const Params& p = c.params;
    o_.block_px = p.get<int>("block_px");
    o_.depth_min_m = p.get<double>("depth_min_m");
    o_.depth_max_m = p.get<double>("depth_max_m");
    o_.rms_c0_m = p.get<double>("rms_c0_m");
    o_.rms_c2 = p.get<double>("rms_c2");
    o_.jump_c0_m = p.get<double>("jump_c0_m");
    o_.jump_c2 = p.get<double>("jump_c2");
    o_.max_missing_share = p.get<double>("max_missing_share");
    o_.min_blocks = p.get<int>("min_blocks");
    o_.min_inliers = p.get<std::int64_t>("min_inliers");
    o_.refine_k = p.get<double>("refine_k");
    o_.ransac_iterations = p.get<int>("ransac_iterations");
    o_.sample_stride_px = p.get<int>("sample_stride_px");
  }

  void process(Context& ctx) override {
    const auto f = ctx.get(kFrame);
    const PinholeCamera& c = f->depth_camera;
    planes::ExtractResult r = planes::extract_planes(f->depth, {c.fx, c.fy, c.cx, c.cy}, o_);
    if (!r.status.empty() && r.status != "no plane found")
      ctx.warn("frame " + std::to_string(ctx.header().seq) + ": " + r.status);
    Planes out;
    out.labels = r.labels;
    out.camera = c;
    out.sample_stride_px = o_.sample_stride_px;
    out.stamp_s = f->stamp_s;
    out.index = f->index;
    for (std::size_t k = 0; k < r.planes.size(); ++k) {
      auto& e = r.planes[k];
      out.planes.push_back({e.normal, e.d, e.centroid, static_cast<int>(k + 1), e.inliers, e.area_m2, e.rms_m,
                            std::move(e.samples)});
    }
    ctx.emit(kPlanes, std::move(out));
  }

 private:
  planes::ExtractOptions o_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlanesNode, "planes")
