// depth_gain: an out-of-tree example node. Multiplies every depth value of an
// RgbdFrame by a gain (e.g. to correct a sensor's depth scale) and passes the
// frame on; colour, calibration and ground truth are kept.
//
// Inputs:  frame (RgbdFrame)
// Outputs: frame (RgbdFrame)
// Params:  gain (double, default 1.0, range [0.5, 2], unitless)
// Threading: stateless, so `parallel: N` may run several instances.
//
//   gain:
//     type: depth_gain
//     params: { gain: 1.02 }
//     inputs: { frame: camera.frame }
#include <rgbdflow/graph/registry.hpp>
#include <rgbdflow/payloads.hpp>

namespace {

class DepthGain : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<rgbdflow::RgbdFrame> kIn{"frame", "input frame"};
  static constexpr rgbdflow::Output<rgbdflow::RgbdFrame> kOut{"frame", "frame with scaled depth"};

  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Scales the depth of every frame by a constant gain.").traits(rgbdflow::kStateless);
    s.input(kIn).output(kOut);
    s.param("gain", 1.0, "depth multiplier").range(0.5, 2.0);
  }

  explicit DepthGain(const rgbdflow::NodeConfig& c) : gain_(c.params.get<double>("gain")) {}

  void process(rgbdflow::Context& ctx) override {
    const auto in = ctx.get(kIn);
    rgbdflow::RgbdFrame out = *in;  // cv::Mat headers share the colour image
    out.depth = in->depth * gain_;  // a new depth buffer: the input stays immutable
    ctx.emit(kOut, std::move(out));
  }

 private:
  double gain_;
};

}  // namespace

RGBDFLOW_NODE(DepthGain, "depth_gain")
