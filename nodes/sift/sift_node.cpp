// sift: SIFT keypoints and 128-D descriptors of each frame's colour image
// (section 3.3 of the enhanced-mapping method, first step of the colour motion).
//
// Inputs:  frame     RgbdFrame  (colour used; the frame is referenced by the output)
// Outputs: features  Features   (keypoints, CV_32F descriptors, colour intrinsics, seq)
// Params:  n_features         int    0     keep the N strongest keypoints, 0 = all
//          n_octave_layers    int    3     DoG layers per octave
//          contrast_threshold double 0.04  DoG contrast threshold (lower: more keypoints)
//          edge_threshold     double 10    principal-curvature ratio limit
//          sigma              double 1.6   [px] Gaussian sigma of the first octave
//          cv_threads         int    0     OpenCV worker threads (cv::setNumThreads, PROCESS-WIDE,
//                                          set when the node is created): 0 = auto (1 when the node
//                                          runs as `parallel: N > 1` instances, else left as is),
//                                          N > 0 = N, -1 = never touch OpenCV's setting
// Threading: stateless (kStateless): `parallel: N` runs N frames at once. OpenCV's SIFT
// parallelises internally (TBB here); N instances on top of that share one TBB arena
// and queue behind each other, so with N > 1 the node makes OpenCV single-threaded and
// the instances are the only parallelism (measured in colour_bench, docs/benchmarks.md).
// A frame without texture gives an empty Features and a counted warning, not an error.
//
//   sift:
//     type: sift
//     parallel: 2
//     inputs: { frame: camera.frame }
//     params: { n_features: 0, contrast_threshold: 0.04 }
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "sift_features.hpp"

namespace rgbdflow {

class SiftNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame; its colour image is used"};
  static constexpr Output<Features> kFeatures{"features", "SIFT keypoints + descriptors of the colour image"};

  static void describe(NodeSpec& s) {
    s.doc("OpenCV SIFT keypoints and descriptors of the colour image.").traits(kStateless);
    s.input(kFrame).output(kFeatures);
    s.param("n_features", 0, "keep the N strongest keypoints; 0 = all").min(0);
    s.param("n_octave_layers", 3, "DoG layers per octave").range(1, 10);
    s.param("contrast_threshold", 0.04, "DoG contrast threshold; lower gives more keypoints").range(0, 1);
    s.param("edge_threshold", 10.0, "principal-curvature ratio limit").range(1, 100);
    s.param("sigma", 1.6, "Gaussian sigma of the first octave").range(0.1, 10).unit("px");
    s.param(
         "cv_threads", 0,
         "OpenCV threads (process-wide): 0 = 1 when parallel instances run, else unchanged; -1 = never set")
        .range(-1, 256);
  }

  explicit SiftNode(const NodeConfig& c) : sift_(options(c.params)) {
    const int n = c.params.get<int>("cv_threads");
    if (n > 0) {
      colour::set_opencv_threads(n);
    } else if (n == 0 && c.instances > 1) {
      colour::set_opencv_threads(1);
    }
  }

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    colour::SiftResult r = sift_.detect(frame->color);
    auto f = std::make_shared<Features>();
    f->keypoints = std::move(r.keypoints);
    f->descriptors = r.descriptors;
    f->image_width = frame->color.cols;
    f->image_height = frame->color.rows;
    f->camera = frame->color_camera;
    f->seq = ctx.header().seq;
    f->frame = frame;
    if (!r.status.empty()) ctx.warn("frame " + std::to_string(f->seq) + ": " + r.status);
    ctx.emit(kFeatures, std::shared_ptr<const Features>(std::move(f)));
  }

 private:
  static colour::SiftOptions options(const Params& p) {
    colour::SiftOptions o;
    o.n_features = p.get<int>("n_features");
    o.n_octave_layers = p.get<int>("n_octave_layers");
    o.contrast_threshold = p.get<double>("contrast_threshold");
    o.edge_threshold = p.get<double>("edge_threshold");
    o.sigma = p.get<double>("sigma");
    return o;
  }
  colour::SiftDetector sift_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::SiftNode, "sift")
