// Output of `rgbdflow eval`: JSON document, text summary and the top-view plot.
#pragma once

#include <string>
#include <vector>

#include "rgbdflow/eval/trajectory_eval.hpp"
#include "rgbdflow/io/io_result.hpp"

namespace rgbdflow::eval {

struct EvalReport {
  std::string gt_file, est_file;
  AteResult ate;
  std::vector<std::pair<std::string, RpeResult>> rpe;  ///< label ("per_frame", "per_second", ...) -> result
};

/// JSON: {"ate": {...stats, alignment, per_pose: [{t_gt, t_est, error_m}]}, "rpe": {label: {...}}}.
std::string to_json(const EvalReport& report, bool per_pose = true);
/// Human-readable lines, one figure per line (what the CLI prints).
std::string to_text(const EvalReport& report);
/// Top view (the two axes of largest ground-truth extent) of ground truth vs the
/// aligned estimate (thin, coloured by pose error, drawn over a wide pale ground-truth
/// band), error segments, a grid on both axes and a legend with the ATE figures. PNG.
io::IoResult plot_top_view(const std::string& path, const AteResult& ate, const std::string& title,
                           int width_px = 1000, int height_px = 800);

}  // namespace rgbdflow::eval
