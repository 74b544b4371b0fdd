// JSON and text output of `rgbdflow eval`.
#include "rgbdflow/eval/eval_report.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

namespace rgbdflow::eval {
namespace {

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

}  // namespace

std::string to_json(const EvalReport& rep, bool per_pose) {
  nlohmann::json j;
  j["gt"] = rep.gt_file;
  j["estimate"] = rep.est_file;
  const AteResult& a = rep.ate;
  nlohmann::json ate;
  ate["ok"] = a.ok;
  if (!a.ok) ate["error"] = a.error;
  ate["alignment"] = alignment_name(a.alignment);
  ate["unit"] = "m";
  if (a.ok) {
    ate["stats"] = stats_json(a.stats);
    ate["scale"] = a.T_gt_est.scale;
    nlohmann::json rot = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rot.push_back({a.T_gt_est.R(r, 0), a.T_gt_est.R(r, 1), a.T_gt_est.R(r, 2)});
    ate["rotation"] = rot;
    ate["translation"] = {a.T_gt_est.t.x(), a.T_gt_est.t.y(), a.T_gt_est.t.z()};
    if (per_pose) {
      nlohmann::json pp = nlohmann::json::array();
      for (std::size_t k = 0; k < a.errors_m.size(); ++k)
        pp.push_back({{"t_gt", a.gt_stamps_s[k]}, {"t_est", a.est_stamps_s[k]}, {"error_m", a.errors_m[k]}});
      ate["per_pose"] = pp;
    }
  }
  j["ate"] = ate;
  nlohmann::json rpe = nlohmann::json::object();
  for (const auto& [label, r] : rep.rpe) {
    nlohmann::json e;
    e["ok"] = r.ok;
    if (!r.ok) e["error"] = r.error;
    e["delta"] = r.options.delta;
    e["delta_unit"] = delta_unit_name(r.options.unit);
    if (r.ok) {
      e["translation_m"] = stats_json(r.trans_m);
      e["rotation_deg"] = stats_json(r.rot_deg);
    }
    rpe[label] = e;
  }
  j["rpe"] = rpe;
  return j.dump(2) + "\n";
}

std::string to_text(const EvalReport& rep) {
  std::string out;
  char buf[512];
  const AteResult& a = rep.ate;
  if (!a.ok) {
    out += "ATE: " + a.error + "\n";
  } else {
    std::snprintf(buf, sizeof(buf),
                  "compared_pose_pairs %zu\nalignment %s (scale %.6f)\n"
                  "absolute_translational_error.rmse %.6f m\nabsolute_translational_error.mean %.6f m\n"
                  "absolute_translational_error.median %.6f m\nabsolute_translational_error.std %.6f m\n"
                  "absolute_translational_error.min %.6f m\nabsolute_translational_error.max %.6f m\n",
                  a.stats.count, alignment_name(a.alignment), a.T_gt_est.scale, a.stats.rmse, a.stats.mean,
                  a.stats.median, a.stats.std, a.stats.min, a.stats.max);
    out += buf;
  }
  for (const auto& [label, r] : rep.rpe) {
    if (!r.ok) {
      out += "RPE " + label + ": " + r.error + "\n";
      continue;
    }
    std::snprintf(buf, sizeof(buf),
                  "RPE %s (delta %g %s): pairs %zu\n"
                  "  translational_error.rmse %.6f m  mean %.6f m  median %.6f m  max %.6f m\n"
                  "  rotational_error.rmse %.6f deg  mean %.6f deg  median %.6f deg  max %.6f deg\n",
                  label.c_str(), r.options.delta, delta_unit_name(r.options.unit), r.trans_m.count,
                  r.trans_m.rmse, r.trans_m.mean, r.trans_m.median, r.trans_m.max, r.rot_deg.rmse,
                  r.rot_deg.mean, r.rot_deg.median, r.rot_deg.max);
    out += buf;
  }
  return out;
}

}  // namespace rgbdflow::eval
