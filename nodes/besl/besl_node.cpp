// besl: rigid transform between the scaled SFM points and the depth points by the
// Besl-McKay / Horn SVD closed form (eq. 6), with iterative rejection of pairs whose
// distance after the transform (eq. 7) exceeds a threshold, optionally from a RANSAC
// start (section 3.4.3 of the enhanced-mapping method).
//
// Inputs:  tie_points   TiePoints      pauta.tie_points (the window; depth in "world")
//          scale        ScaleEstimate  pauta.scale (same seq)
// Outputs: registration Registration   T_depth_sfm + scale + the per-iteration table
//          report       Report         at end of stream: the last registration as JSON and
//                                      a Markdown table in the layout of the paper's Table 2
// Params:  thresholds_m        list<double> [0.2, 0.1, 0.05]  rejection thresholds, in order [m]
//          max_iterations      int    50     per threshold
//          ransac              bool   true   3-point RANSAC start
//          ransac_iterations   int    500
//          ransac_threshold_m  double 0.05   [m]
//          seed                int    1
//          report_name         string "registration"  file stem for report_writer
// Threading: stateless per message (but the report is the last message's), one instance.
//
//   besl:
//     type: besl
//     inputs: { tie_points: pauta.tie_points, scale: pauta.scale }
//     params: { thresholds_m: [0.2, 0.1, 0.05], ransac: true }
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "besl/algo/besl.hpp"
#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

namespace {

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

class BeslNode : public Node {
 public:
  static constexpr Input<TiePoints> kTies{"tie_points", "scaled pairs: sfm (SFM frame) and depth (world)"};
  static constexpr Input<ScaleEstimate> kScale{"scale", "global scale (pauta)"};
  static constexpr Output<Registration> kRegistration{"registration",
                                                      "T_depth_sfm, scale and the Table-2 rows"};
  static constexpr Output<Report> kReport{"report",
                                          "registration report (JSON + Markdown), at end of stream"};

  static void describe(NodeSpec& s) {
    s.doc(
        "Besl-McKay rigid registration of scaled SFM points to depth points with threshold rejection (eqs. "
        "6-7).");
    s.input(kTies).input(kScale).output(kRegistration).output(kReport);
    s.param("thresholds_m", std::vector<double>{0.2, 0.1, 0.05}, "rejection thresholds, applied in order")
        .unit("m");
    s.param("max_iterations", 50, "iterations per threshold").range(1, 10000);
    s.param("ransac", true, "initial transform from a 3-point RANSAC");
    s.param("ransac_iterations", 500, "RANSAC samples").range(1, 1000000);
    s.param("ransac_threshold_m", 0.05, "RANSAC consensus distance").range(1e-6, 100).unit("m");
    s.param("seed", 1, "RANSAC seed").min(0);
    s.param("report_name", "registration", "report file stem");
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      const auto t = p.get<std::vector<double>>("thresholds_m");
      if (t.empty() || std::any_of(t.begin(), t.end(), [](double x) { return !(x > 0); }))
        e.error("thresholds_m", "expected at least one threshold, each > 0 m, got " + param_value_str(t));
    });
  }

  explicit BeslNode(const NodeConfig& c) : report_name_(c.params.get<std::string>("report_name")) {
    const Params& p = c.params;
    opt_.thresholds_m = p.get<std::vector<double>>("thresholds_m");
    opt_.max_iterations_per_threshold = p.get<int>("max_iterations");
    opt_.ransac = p.get<bool>("ransac");
    opt_.ransac_iterations = p.get<int>("ransac_iterations");
    opt_.ransac_threshold_m = p.get<double>("ransac_threshold_m");
    opt_.seed = static_cast<std::uint64_t>(p.get<std::int64_t>("seed"));
  }

  void process(Context& ctx) override {
    const auto ties = ctx.get(kTies);
    const auto scale = ctx.get(kScale);
    if (!ties || !scale) return;
    Registration reg;
    reg.scale = scale->scale;
    final_rms_m_ = 0;
    final_points_ = 0;
    if (!scale->valid) {
      reg.status = "no scale: " + scale->status;
    } else {
      const Eigen::Vector3d sxyz =
          scale->per_axis ? scale->scale_xyz : Eigen::Vector3d::Constant(scale->scale);
      const mapping::BeslResult r = mapping::register_points(ties->sfm, ties->depth, sxyz, opt_);
      reg.valid = r.valid;
      reg.status = r.status;
      reg.T_depth_sfm = r.T_depth_sfm;
      for (const auto& it : r.iterations)
        reg.iterations.push_back({it.threshold_m, it.iteration, it.check_points, it.mean_abs_error_m});
      final_rms_m_ = r.final_rms_m;
      final_points_ = static_cast<int>(r.inliers.size());
    }
    last_ = reg;
    last_scale_ = *scale;
    last_pairs_ = ties->sfm.size();
    last_frame_ = ties->sfm_frame;
    ctx.emit(kRegistration, std::move(reg));
  }

  void flush(Context& ctx) override { ctx.emit(kReport, make_report()); }

 private:
  [[nodiscard]] Report make_report() const {
    Report rep;
    rep.name = report_name_;
    nlohmann::json j;
    j["method"] = "Besl-McKay SVD registration with iterative threshold rejection (eqs. 6-7)";
    if (!last_) {
      j["valid"] = false;
      j["status"] = "no tie points reached the registration";
      rep.json = j.dump(2);
      rep.markdown = "# Registration\n\nNo tie points reached the registration.\n";
      return rep;
    }
    const Registration& r = *last_;
    j["valid"] = r.valid;
    j["status"] = r.status;
    j["sfm_frame"] = last_frame_;
    j["pairs"] = last_pairs_;
    j["scale"] = {
        {"value", last_scale_.scale},
        {"per_axis", last_scale_.per_axis},
        {"scale_xyz", {last_scale_.scale_xyz.x(), last_scale_.scale_xyz.y(), last_scale_.scale_xyz.z()}},
        {"valid", last_scale_.valid},
        {"status", last_scale_.status},
        {"ratios_used", last_scale_.ratios_used},
        {"inliers", last_scale_.inliers},
        {"sigma", last_scale_.sigma},
        {"iterations", last_scale_.iterations}};
    const Eigen::Matrix4d m = r.T_depth_sfm.matrix();
    j["T_depth_sfm"] = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) j["T_depth_sfm"].push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
    j["final_rms_m"] = final_rms_m_;
    j["final_points"] = final_points_;
    std::string md = "# Registration (Besl-McKay, eqs. 6-7)\n\n";
    md += "Status: " + r.status + "  \n";
    md += "Scale: " + fmt(last_scale_.scale, 6) + " (" + std::to_string(last_scale_.inliers) + " of " +
          std::to_string(last_scale_.ratios_used) + " ratios, sigma " + fmt(last_scale_.sigma, 6) + ", " +
          std::to_string(last_scale_.iterations) + " Pauta iterations)  \n";
    md += "Tie points: " + std::to_string(last_pairs_) + " in SFM frame `" + last_frame_ + "`\n\n";
    md +=
        "| Threshold (m) | Iteration | Check points | Mean abs error X (m) | Mean abs error Y (m) | Mean abs "
        "error Z (m) |\n";
    md += "|---:|---:|---:|---:|---:|---:|\n";
    j["iterations"] = nlohmann::json::array();
    for (const auto& it : r.iterations) {
      j["iterations"].push_back(
          {{"threshold_m", it.threshold_m},
           {"iteration", it.iteration},
           {"check_points", it.check_points},
           {"mean_abs_error_m",
            {it.mean_abs_error_m.x(), it.mean_abs_error_m.y(), it.mean_abs_error_m.z()}}});
      md += "| " + fmt(it.threshold_m, 3) + " | " + std::to_string(it.iteration) + " | " +
            std::to_string(it.check_points) + " | " + fmt(it.mean_abs_error_m.x(), 4) + " | " +
            fmt(it.mean_abs_error_m.y(), 4) + " | " + fmt(it.mean_abs_error_m.z(), 4) + " |\n";
    }
    rep.json = j.dump(2);
    rep.markdown = md;
    return rep;
  }

  mapping::BeslOptions opt_;
  std::string report_name_;
  std::optional<Registration> last_;
  ScaleEstimate last_scale_;
  std::size_t last_pairs_ = 0;
  std::string last_frame_;
  double final_rms_m_ = 0;
  int final_points_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::BeslNode, "besl")
