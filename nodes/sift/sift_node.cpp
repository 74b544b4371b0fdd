// sift: OpenCV SIFT keypoints and 128-D descriptors of each frame's colour image
// (section 3.3 of the enhanced-mapping method, first step of the colour motion).
// Threading: stateless (`parallel: N`); with N > 1 and cv_threads 0 OpenCV is made
// single-threaded so the instances do not queue on its shared TBB arena.
// A frame without texture gives an empty Features and a counted warning, not an error.
// `stride: N` detects on every N-th frame only (the matcher makes keyframes of those);
// the others pass through at once with detected = false. With the optional `gate` input
// (keyframe_gate.decision) the gate's decision replaces the stride.
// `first_octave: 0` detects from the native resolution instead of OpenCV's doubled
// image (algo/features/dog.hpp): ~0.4-0.5x the CPU, a third to a half of the keypoints.
//
//   sift: { type: sift, parallel: 2, inputs: { frame: camera.frame } }
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class SiftNode : public Node {
 public:
  static constexpr Input<RgbdFrame> kFrame{"frame", "RGB-D frame; its colour image is used"};
  static constexpr Input<DetectDecision> kGate{"gate", "detect or not (keyframe_gate); replaces stride",
                                               true};
  static constexpr Output<Features> kFeatures{"features", "SIFT keypoints + descriptors of the colour image"};

  struct Threads {
    int cv_threads = 0;  ///< process-wide OpenCV threads: 0 = auto, -1 = never set
  };
  struct Stride {
    int stride = 1;  ///< detect on frames whose seq is a multiple of this [frames]
  };

  static void describe(NodeSpec& s) {
    using O = colour::SiftOptions;
    s.doc("OpenCV SIFT keypoints and descriptors of the colour image.").traits(kStateless);
    s.input(kFrame).input(kGate).output(kFeatures);
    s.param(&O::n_features, "n_features", "keep the N strongest keypoints; 0 = all").min(0);
    s.param(&O::n_octave_layers, "n_octave_layers", "DoG layers per octave").range(1, 10);
    s.param(&O::contrast_threshold, "contrast_threshold",
            "DoG contrast threshold; lower gives more keypoints")
        .range(0, 1);
    s.param(&O::edge_threshold, "edge_threshold", "principal-curvature ratio limit").range(1, 100);
    s.param(&O::sigma, "sigma", "Gaussian sigma of the first octave").range(0.1, 10).unit("px");
    s.param(&O::image_scale, "image_scale",
            "detect on the colour image resized by this factor; keypoints in full-resolution pixels")
        .range(0.05, 1);
    s.param(
         &O::first_octave, "first_octave",
         "-1: OpenCV's detector on the image doubled; 0: DoG detection at native resolution (faster, fewer "
         "keypoints)")
        .range(-1, 0);
    s.param(
         &Threads::cv_threads, "cv_threads",
         "OpenCV threads (process-wide): 0 = 1 when parallel instances run, else unchanged; -1 = never set")
        .range(-1, 256);
    s.param(&Stride::stride, "stride",
            "detect on every N-th frame (seq % N == 0); the others pass with detected = false, no keypoints")
        .range(1, 1000)
        .unit("frames");
  }

  explicit SiftNode(const NodeConfig& c)
      : sift_(c.params.bind<colour::SiftOptions>()), stride_(c.params.bind<Stride>().stride) {
    const int n = c.params.bind<Threads>().cv_threads;
    if (n > 0) {
      colour::set_opencv_threads(n);
    } else if (n == 0 && c.instances > 1) {
      colour::set_opencv_threads(1);
    }
  }

  void process(Context& ctx) override {
    const auto frame = ctx.get(kFrame);
    auto f = std::make_shared<Features>();
    const auto gate = ctx.get(kGate);
    f->detected = gate ? gate->detect : ctx.header().seq % static_cast<std::uint64_t>(stride_) == 0;
    colour::SiftResult r;
    if (f->detected) {
      r = sift_.detect(frame->color);
    } else {
      r.descriptors.create(0, 128, CV_32F);
    }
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
  colour::SiftDetector sift_;
  int stride_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::SiftNode, "sift")
