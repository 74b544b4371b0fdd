// `rgbdflow calibrate --color DIR [--ir DIR]`: checkerboard calibration of the colour
// and infrared (depth) cameras, their extrinsics when both are given, written as the
// intrinsics YAML that tum_rgbd (camera_file) and the other sources read.
// Algorithms: rgbdflow_calib.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <regex>

#include "commands.hpp"
#include "rgbdflow/calib/calibrate.hpp"
#include "rgbdflow/io/camera_yaml.hpp"

namespace rgbdflow::cli {
namespace {

struct CalibrateArgs {
  std::string color_dir, ir_dir, out = "camera.yaml", board = "9x6";
  double square_m = 0.025, depth_scale = 0;
  bool no_stereo = false, zero_tangent = false, k3 = false;
};

void print_camera(const char* what, const calib::CameraResult& r) {
  int found = 0;
  std::string missing;
  for (const auto& d : r.detections) {
    if (d.found)
      ++found;
    else
      missing += (missing.empty() ? "" : ", ") + d.name;
  }
  std::printf("%s: board in %d of %zu images; fx %.3f fy %.3f cx %.3f cy %.3f px; RMS %.4f px\n", what, found,
              r.detections.size(), r.camera.fx, r.camera.fy, r.camera.cx, r.camera.cy, r.rms_px);
  if (!missing.empty()) std::printf("  no board in: %s\n", missing.c_str());
}

int run_calibrate(const CalibrateArgs& a) {
  calib::CalibOptions o;
  std::smatch m;
  if (!std::regex_match(a.board, m, std::regex(R"((\d+)x(\d+))"))) {
    std::cerr << "rgbdflow calibrate: --board '" << a.board
              << "': expected COLSxROWS inner corners, e.g. 9x6\n";
    return kExitUsage;
  }
  o.board.cols = std::stoi(m[1]);
  o.board.rows = std::stoi(m[2]);
  o.board.square_m = a.square_m;
  o.fix_k3 = !a.k3;
  o.zero_tangent = a.zero_tangent;

  io::CameraCalibration cal;
  auto calibrate_dir = [&](const std::string& dir, const char* what, calib::CameraResult& out) {
    const calib::ImageFolder f = calib::load_image_folder(dir);
    if (!f.ok) {
      std::cerr << "rgbdflow calibrate: " << f.error << "\n";
      return false;
    }
    out = calib::calibrate_camera(f.images, f.names, o);
    if (!out.ok) {
      std::cerr << "rgbdflow calibrate: " << what << " camera (" << dir << "): " << out.error << "\n";
      return false;
    }
    print_camera(what, out);
    return true;
  };
  calib::CameraResult color, ir;
  if (!calibrate_dir(a.color_dir, "colour", color)) return kExitRuntimeFailure;
  cal.color = color.camera;
  cal.color_distortion = color.distortion;
  cal.color_rms_px = color.rms_px;
  if (!a.ir_dir.empty()) {
    if (!calibrate_dir(a.ir_dir, "infrared", ir)) return kExitRuntimeFailure;
    cal.depth = ir.camera;
    cal.depth_distortion = ir.distortion;
    cal.depth_rms_px = ir.rms_px;
    if (!a.no_stereo) {
      const calib::StereoResult st = calib::calibrate_stereo(color, ir, o);
      if (!st.ok) {
        std::cerr << "rgbdflow calibrate: extrinsics: " << st.error << "\n";
        return kExitRuntimeFailure;
      }
      cal.T_color_depth = st.T_color_depth;
      cal.stereo_rms_px = st.rms_px;
      const Eigen::Vector3d t = st.T_color_depth.translation();
      std::printf(
          "extrinsics (depth -> colour) from %d pairs: t = (%.4f, %.4f, %.4f) m, rotation %.3f deg; RMS %.4f "
          "px\n",
          st.pairs, t.x(), t.y(), t.z(), Eigen::AngleAxisd(st.T_color_depth.rotation()).angle() * 180 / M_PI,
          st.rms_px);
    }
  }
  if (a.depth_scale > 0) cal.depth_scale = a.depth_scale;
  const auto w = io::write_camera_yaml(
      a.out, cal,
      "written by rgbdflow calibrate (board " + a.board + ", " + std::to_string(a.square_m) + " m squares)");
  if (!w) {
    std::cerr << "rgbdflow calibrate: " << w.error << "\n";
    return kExitRuntimeFailure;
  }
  std::printf("wrote %s\n", a.out.c_str());
  return kExitOk;
}

}  // namespace

void add_calibrate_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Checkerboard calibration of the colour and infrared cameras; writes the intrinsics YAML");
  cmd->add_option("--color", args->color_dir, "folder of colour images of the checkerboard")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--ir", args->ir_dir,
                  "folder of infrared images (same file names as the colour views pair them)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--board", args->board, "inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square", args->square_m, "square side [m]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("-o,--out", args->out, "intrinsics YAML to write")->capture_default_str();
  cmd->add_option("--depth-scale", args->depth_scale,
                  "depth_scale written to the YAML (raw units per metre)");
  cmd->add_flag("--no-stereo", args->no_stereo, "skip the colour/infrared extrinsics");
  cmd->add_flag("--zero-tangent", args->zero_tangent, "fix tangential distortion to zero");
  cmd->add_flag("--k3", args->k3, "estimate k3 too");
  cmd->callback([args, &exit_code] { exit_code = run_calibrate(*args); });
}

}  // namespace rgbdflow::cli
