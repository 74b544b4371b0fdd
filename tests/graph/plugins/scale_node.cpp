// A real node plugin for the harness and loader tests: multiplies doubles.
#include "rgbdflow/graph/registry.hpp"

namespace {

class Scale : public rgbdflow::Node {
 public:
  static constexpr rgbdflow::Input<double> kIn{"in", "value to scale"};
  static constexpr rgbdflow::Output<double> kOut{"out", "scaled value"};
  static void describe(rgbdflow::NodeSpec& s) {
    s.doc("Multiplies every value by a factor.").traits(rgbdflow::kStateless);
    s.input(kIn).output(kOut);
    s.param(&Options::factor, "factor", "multiplier").range(-10, 10);
  }
  explicit Scale(const rgbdflow::NodeConfig& c) : o_(c.params.bind<Options>()) {}
  void process(rgbdflow::Context& ctx) override { ctx.emit(kOut, *ctx.get(kIn) * o_.factor); }

 private:
  struct Options {
    double factor = 2.0;
  };
  Options o_;
};

}  // namespace

RGBDFLOW_NODE(Scale, "test_scale")
