// planes: planes of the organised depth image by agglomerative hierarchical clustering
// (Feng, Taguchi & Kamat, ICRA 2014, Alg. 1-3) with a RANSAC + least-squares refinement
// per plane (rgbdflow_planes, plane_extraction.hpp); emits them with the label image.
// Threading: stateless (may run as `parallel: N`).
//   planes: { type: planes, inputs: { frame: camera.frame }, params: { min_inliers: 1500 } }
#include <string>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/planes/plane_extraction.hpp"

namespace rgbdflow {

class PlanesNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame (depth is used)"};
  static constexpr Output<Planes> kPlanes{"planes", "planes of the depth frame + label image"};

  static void describe(NodeSpec& s) {
    using O = planes::ExtractOptions;
    s.doc("Extracts planes from the depth image (AHC, Feng et al. 2014) with RANSAC refinement.")
        .traits(kStateless);
    s.input(kFrame).output(kPlanes);
    s.param(&O::block_px, "block_px", "AHC cell side").range(2, 64).unit("px");
    s.param(&O::depth_min_m, "depth_min_m", "nearer depth is ignored").min(0).unit("m");
    s.param(&O::depth_max_m, "depth_max_m", "farther depth is ignored").min(0).unit("m");
    s.param(&O::rms_c0_m, "rms_c0_m", "plane RMS threshold T(z) = c0 + c2 z^2: c0").min(0).unit("m");
    s.param(&O::rms_c2, "rms_c2", "T(z): c2").min(0).unit("1/m");
    s.param(&O::jump_c0_m, "jump_c0_m", "depth discontinuity c0 + c2 z^2: c0").min(0).unit("m");
    s.param(&O::jump_c2, "jump_c2", "depth discontinuity: c2").min(0).unit("1/m");
    s.param(&O::max_missing_share, "max_missing_share",
            "cells with a larger share of missing depth are rejected")
        .range(0, 0.99);
    s.param(&O::min_blocks, "min_blocks", "cells a plane needs").min(1);
    s.param(&O::min_inliers, "min_inliers", "pixels a plane needs").min(3);
    s.param(&O::refine_k, "refine_k", "pixel inlier distance = refine_k T(z)").range(0.1, 20);
    s.param(&O::ransac_iterations, "ransac_iterations", "RANSAC hypotheses per plane; 0: least squares only")
        .min(0);
    s.param(&O::sample_stride_px, "sample_stride_px", "plane samples: every n-th pixel in both directions")
        .range(1, 64)
        .unit("px");
  }

  explicit PlanesNode(const NodeConfig& c) : o_(c.params.bind<planes::ExtractOptions>()) {}

  void process(Context& ctx) override {
    std::string status;
    Planes out = planes::frame_planes(*ctx.get(kFrame), o_, &status);
    if (!status.empty() && status != "no plane found")
      ctx.warn("frame " + std::to_string(ctx.header().seq) + ": " + status);
    ctx.emit(kPlanes, std::move(out));
  }

 private:
  planes::ExtractOptions o_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::PlanesNode, "planes")
