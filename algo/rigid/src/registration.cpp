// Registration of a tie-point window and its Table-2 report.
#include "rgbdflow/rigid/registration.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

namespace rgbdflow::mapping {

namespace {

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

RegistrationRecord register_tie_points(const TiePoints& ties, const ScaleEstimate& scale,
                                       const BeslOptions& options) {
  RegistrationRecord rec;
  Registration& reg = rec.registration;
  reg.scale = scale.scale;
  if (!scale.valid) {
    reg.status = "no scale: " + scale.status;
  } else {
    const Eigen::Vector3d sxyz = scale.per_axis ? scale.scale_xyz : Eigen::Vector3d::Constant(scale.scale);
    const BeslResult r = register_points(ties.sfm, ties.depth, sxyz, options);
    reg.valid = r.valid;
    reg.status = r.status;
    reg.T_depth_sfm = r.T_depth_sfm;
    for (const auto& it : r.iterations)
      reg.iterations.push_back({it.threshold_m, it.iteration, it.check_points, it.mean_abs_error_m});
    rec.final_rms_m = r.final_rms_m;
    rec.final_points = static_cast<int>(r.inliers.size());
  }
  rec.scale = scale;
  rec.pairs = ties.sfm.size();
  rec.sfm_frame = ties.sfm_frame;
  return rec;
}

Report registration_report(const std::string& name, const RegistrationRecord* last) {
  Report rep;
  rep.name = name;
  nlohmann::json j;
  j["method"] = "Besl-McKay SVD registration with iterative threshold rejection (eqs. 6-7)";
  if (last == nullptr) {
    j["valid"] = false;
    j["status"] = "no tie points reached the registration";
    rep.json = j.dump(2);
    rep.markdown = "# Registration\n\nNo tie points reached the registration.\n";
    return rep;
  }
  const Registration& r = last->registration;
  const ScaleEstimate& sc = last->scale;
  j["valid"] = r.valid;
  j["status"] = r.status;
  j["sfm_frame"] = last->sfm_frame;
  j["pairs"] = last->pairs;
  j["scale"] = {{"value", sc.scale},
                {"per_axis", sc.per_axis},
                {"scale_xyz", {sc.scale_xyz.x(), sc.scale_xyz.y(), sc.scale_xyz.z()}},
                {"valid", sc.valid},
                {"status", sc.status},
                {"ratios_used", sc.ratios_used},
                {"inliers", sc.inliers},
                {"sigma", sc.sigma},
                {"iterations", sc.iterations}};
  const Eigen::Matrix4d m = r.T_depth_sfm.matrix();
  j["T_depth_sfm"] = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) j["T_depth_sfm"].push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  j["final_rms_m"] = last->final_rms_m;
  j["final_points"] = last->final_points;
  std::string md = "# Registration (Besl-McKay, eqs. 6-7)\n\n";
  md += "Status: " + r.status + "  \n";
  md += "Scale: " + fmt(sc.scale, 6) + " (" + std::to_string(sc.inliers) + " of " +
        std::to_string(sc.ratios_used) + " ratios, sigma " + fmt(sc.sigma, 6) + ", " +
        std::to_string(sc.iterations) + " Pauta iterations)  \n";
  md += "Tie points: " + std::to_string(last->pairs) + " in SFM frame `" + last->sfm_frame + "`\n\n";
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
         {"mean_abs_error_m", {it.mean_abs_error_m.x(), it.mean_abs_error_m.y(), it.mean_abs_error_m.z()}}});
    md += "| " + fmt(it.threshold_m, 3) + " | " + std::to_string(it.iteration) + " | " +
          std::to_string(it.check_points) + " | " + fmt(it.mean_abs_error_m.x(), 4) + " | " +
          fmt(it.mean_abs_error_m.y(), 4) + " | " + fmt(it.mean_abs_error_m.z(), 4) + " |\n";
  }
  rep.json = j.dump(2);
  rep.markdown = md;
  return rep;
}

}  // namespace rgbdflow::mapping
