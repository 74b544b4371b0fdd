// besl: rigid transform between the scaled SFM points and the depth points by the
// Besl-McKay / Horn SVD closed form (eq. 6), with iterative rejection of pairs whose
// distance after the transform exceeds a threshold (eq. 7), from a RANSAC start
// (section 3.4.3 of the enhanced-mapping method). At end of stream: the last
// registration as a report (JSON + Markdown, the paper's Table 2). One instance.
//
//   besl: { type: besl, inputs: { tie_points: pauta.tie_points, scale: pauta.scale } }
#include <algorithm>
#include <optional>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow/rigid/registration.hpp"

namespace rgbdflow {

class BeslNode : public Node {
 public:
  static constexpr Input<TiePoints> kTies{"tie_points", "scaled pairs: sfm (SFM frame) and depth (world)"};
  static constexpr Input<ScaleEstimate> kScale{"scale", "global scale (pauta)"};
  static constexpr Output<Registration> kRegistration{"registration",
                                                      "T_depth_sfm, scale and the Table-2 rows"};
  static constexpr Output<Report> kReport{"report",
                                          "registration report (JSON + Markdown), at end of stream"};

  struct ReportOptions {
    std::string report_name = "registration";
  };

  static void describe(NodeSpec& s) {
    using B = mapping::BeslOptions;
    s.doc(
        "Besl-McKay rigid registration of scaled SFM points to depth points with threshold rejection (eqs. "
        "6-7).");
    s.input(kTies).input(kScale).output(kRegistration).output(kReport);
    s.param(&B::thresholds_m, "thresholds_m", "rejection thresholds, applied in order").unit("m");
    s.param(&B::max_iterations_per_threshold, "max_iterations", "iterations per threshold").range(1, 10000);
    s.param(&B::ransac, "ransac", "initial transform from a 3-point RANSAC");
    s.param(&B::ransac_iterations, "ransac_iterations", "RANSAC samples").range(1, 1000000);
    s.param(&B::ransac_threshold_m, "ransac_threshold_m", "RANSAC consensus distance")
        .range(1e-6, 100)
        .unit("m");
    s.param(&B::seed, "seed", "RANSAC seed");
    s.param(&ReportOptions::report_name, "report_name", "report file stem");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const auto t = c.params.bind<B>().thresholds_m;
      if (t.empty() || std::any_of(t.begin(), t.end(), [](double x) { return !(x > 0); }))
        e.error("thresholds_m", "expected at least one threshold, each > 0 m, got " + param_value_str(t));
    });
  }

  explicit BeslNode(const NodeConfig& c)
      : opt_(c.params.bind<mapping::BeslOptions>()), report_(c.params.bind<ReportOptions>()) {}

  void process(Context& ctx) override {
    const auto ties = ctx.get(kTies);
    const auto scale = ctx.get(kScale);
    if (!ties || !scale) return;
    last_ = mapping::register_tie_points(*ties, *scale, opt_);
    ctx.emit(kRegistration, Registration(last_->registration));
  }

  void flush(Context& ctx) override {
    ctx.emit(kReport, mapping::registration_report(report_.report_name, last_ ? &*last_ : nullptr));
  }

 private:
  mapping::BeslOptions opt_;
  ReportOptions report_;
  std::optional<mapping::RegistrationRecord> last_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::BeslNode, "besl")
