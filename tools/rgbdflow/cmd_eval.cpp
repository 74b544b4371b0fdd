// `rgbdflow eval --gt GT.txt --est EST.txt`: absolute trajectory error and relative
// pose error as the TUM RGB-D benchmark defines them (evaluate_ate.py,
// evaluate_rpe.py), optional JSON and a top-view PNG plot. Algorithms: rgbdflow_eval.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "rgbdflow/eval/eval_report.hpp"
#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/io/trajectory.hpp"

namespace rgbdflow::cli {
namespace {

struct EvalArgs {
  std::string gt, est, align = "rigid", plot, json, rpe_unit;
  double rpe_delta = 0;  // 0: not given
  double max_difference_s = 0.02, offset_s = 0;
  double fail_above_m = -1;
  bool quiet = false;
};

int run_eval(const EvalArgs& a) {
  const auto gt = io::read_tum_trajectory(a.gt);
  if (!gt) {
    std::cerr << "rgbdflow eval: " << gt.error << "\n";
    return kExitUsage;
  }
  const auto est = io::read_tum_trajectory(a.est);
  if (!est) {
    std::cerr << "rgbdflow eval: " << est.error << "\n";
    return kExitUsage;
  }
  eval::EvalReport rep;
  rep.gt_file = a.gt;
  rep.est_file = a.est;
  eval::AteOptions ao;
  ao.alignment = a.align == "none"  ? eval::Alignment::kNone
                 : a.align == "sim" ? eval::Alignment::kSimilarity
                                    : eval::Alignment::kRigid;
  ao.offset_s = a.offset_s;
  ao.max_difference_s = a.max_difference_s;
  rep.ate = eval::evaluate_ate(gt.poses, est.poses, ao);

  // RPE per frame and per second; the scale of a similarity alignment is applied to
  // the estimated relative translations.
  auto rpe = [&](double delta, eval::DeltaUnit unit) {
    eval::RpeOptions ro;
    ro.delta = delta;
    ro.unit = unit;
    ro.offset_s = a.offset_s;
    if (ao.alignment == eval::Alignment::kSimilarity && rep.ate.ok) ro.scale = rep.ate.T_gt_est.scale;
    return eval::evaluate_rpe(gt.poses, est.poses, ro);
  };
  rep.rpe.emplace_back("per_frame", rpe(1.0, eval::DeltaUnit::kFrames));
  rep.rpe.emplace_back("per_second", rpe(1.0, eval::DeltaUnit::kSeconds));
  if (a.rpe_delta > 0 || !a.rpe_unit.empty()) {
    const auto unit = a.rpe_unit == "s" ? eval::DeltaUnit::kSeconds : eval::DeltaUnit::kFrames;
    rep.rpe.emplace_back("custom", rpe(a.rpe_delta > 0 ? a.rpe_delta : 1.0, unit));
  }

  if (!a.quiet) std::cout << eval::to_text(rep);
  if (!a.json.empty()) {
    if (const io::IoResult r = io::write_file_atomic(a.json, eval::to_json(rep)); !r) {
      std::cerr << "rgbdflow eval: " << r.error << "\n";
      return kExitRuntimeFailure;
    }
  }
  if (!a.plot.empty() && rep.ate.ok) {
    const auto r = eval::plot_top_view(a.plot, rep.ate, a.est + " vs " + a.gt);
    if (!r) {
      std::cerr << "rgbdflow eval: " << r.error << "\n";
      return kExitRuntimeFailure;
    }
  }
  if (!rep.ate.ok) {
    std::cerr << "rgbdflow eval: " << rep.ate.error << "\n";
    return kExitRuntimeFailure;
  }
  if (a.fail_above_m >= 0 && rep.ate.stats.rmse > a.fail_above_m) {
    std::cerr << "rgbdflow eval: ATE RMSE " << rep.ate.stats.rmse << " m exceeds --fail-above "
              << a.fail_above_m << " m\n";
    return kExitRuntimeFailure;
  }
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Trajectory accuracy (TUM definitions): ATE with rigid/similarity alignment, RPE per frame/second");
  cmd->add_option("--gt", args->gt, "ground-truth trajectory (TUM format)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--est", args->est, "estimated trajectory (TUM format)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--align", args->align, "alignment of the estimate: rigid (Horn), sim (with scale), none")
      ->check(CLI::IsMember({"rigid", "sim", "none"}))
      ->capture_default_str();
  cmd->add_option("--max-diff", args->max_difference_s, "timestamp association window [s]")
      ->capture_default_str();
  cmd->add_option("--offset", args->offset_s, "time offset added to the estimate [s]")->capture_default_str();
  cmd->add_option("--rpe-delta", args->rpe_delta,
                  "extra RPE with this fixed delta (besides 1 frame and 1 s)");
  cmd->add_option("--rpe-unit", args->rpe_unit, "unit of --rpe-delta: frames or s")
      ->check(CLI::IsMember({"frames", "s"}));
  cmd->add_option("--plot", args->plot, "write a top-view PNG of ground truth vs aligned estimate");
  cmd->add_option("--json", args->json, "write all figures (and per-pose errors) as JSON");
  cmd->add_option("--fail-above", args->fail_above_m, "exit 3 when the ATE RMSE exceeds this [m]");
  cmd->add_flag("-q,--quiet", args->quiet, "print nothing on success");
  cmd->callback([args, &exit_code] { exit_code = run_eval(*args); });
}

}  // namespace rgbdflow::cli
