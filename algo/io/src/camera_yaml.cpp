// Intrinsics YAML reader/writer (format in camera_yaml.hpp) and the TUM presets.
#include "rgbdflow/io/camera_yaml.hpp"

#include "rgbdflow/io/atomic_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace rgbdflow::io {
namespace {

struct PartialCamera {
  std::optional<double> width, height, fx, fy, cx, cy;
  std::vector<double> distortion;
};

// Reads the camera keys of one map; returns "" or an error naming the key and line.
std::string read_keys(const std::string& path, const YAML::Node& map, PartialCamera& c) {
  auto num = [&](const char* key, std::optional<double>& out) -> std::string {
    const YAML::Node n = map[key];
    if (!n) return "";
    try {
      out = n.as<double>();
    } catch (const YAML::Exception&) {
      return where(path, n.Mark().line + 1, std::string("'") + key + "' must be a number");
    }
    return "";
  };
  for (auto [k, v] : {std::pair{"width", &c.width},
                      {"height", &c.height},
                      {"fx", &c.fx},
                      {"fy", &c.fy},
                      {"cx", &c.cx},
                      {"cy", &c.cy}}) {
    if (auto e = num(k, *v); !e.empty()) return e;
  }
  if (const YAML::Node d = map["distortion"]) {
    try {
      c.distortion = d.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      return where(path, d.Mark().line + 1, "'distortion' must be a list of numbers");
    }
  }
  return "";
}

std::string complete(const std::string& path, int line, const char* what, const PartialCamera& base,
                     const PartialCamera& over, PinholeCamera& cam, std::vector<double>& dist) {
  auto pick = [&](const std::optional<double>& o, const std::optional<double>& b) { return o ? o : b; };
  const auto w = pick(over.width, base.width), h = pick(over.height, base.height);
  const auto fx = pick(over.fx, base.fx), fy = pick(over.fy, base.fy);
  const auto cx = pick(over.cx, base.cx), cy = pick(over.cy, base.cy);
  if (!w || !h || !fx || !fy || !cx || !cy)
    return where(path, line,
                 std::string("incomplete ") + what + " camera: need width, height, fx, fy, cx, cy");
  if (*w <= 0 || *h <= 0 || *fx <= 0 || *fy <= 0)
    return where(path, line, std::string(what) + " camera: width, height, fx, fy must be positive");
  cam = {static_cast<int>(*w), static_cast<int>(*h), *fx, *fy, *cx, *cy};
  dist = over.distortion.empty() ? base.distortion : over.distortion;
  return "";
}

void emit_camera(std::ostream& out, const std::string& indent, const PinholeCamera& c) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "%swidth: %d\n%sheight: %d\n%sfx: %.6f\n%sfy: %.6f\n%scx: %.6f\n%scy: %.6f\n", indent.c_str(),
                c.width, indent.c_str(), c.height, indent.c_str(), c.fx, indent.c_str(), c.fy, indent.c_str(),
                c.cx, indent.c_str(), c.cy);
  out << buf;
}

void emit_list(std::ostream& out, const std::vector<double>& v) {
  out << "[";
  char buf[64];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%s%.9g", i ? ", " : "", v[i]);
    out << buf;
  }
  out << "]";
}

}  // namespace

CameraReadResult read_camera_yaml(const std::string& path) {
  CameraReadResult r;
  auto fail = [&](std::string msg) {
    r.ok = false;
    r.error = std::move(msg);
    return r;
  };
  if (!std::filesystem::exists(path)) return fail(where(path, 0, "no such file"));
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    return fail(where(path, e.mark.line + 1, e.msg));
  } catch (const YAML::Exception& e) {
    return fail(where(path, 0, e.what()));
  }
  if (!root.IsMap())
    return fail(where(path, 1, "expected a map of intrinsics (width, height, fx, fy, cx, cy)"));
  PartialCamera base, color, depth;
  if (auto e = read_keys(path, root, base); !e.empty()) return fail(e);
  int color_line = 1, depth_line = 1;
  if (const YAML::Node c = root["color"]) {
    if (!c.IsMap()) return fail(where(path, c.Mark().line + 1, "'color' must be a map"));
    color_line = c.Mark().line + 1;
    if (auto e = read_keys(path, c, color); !e.empty()) return fail(e);
  }
  if (const YAML::Node d = root["depth"]) {
    if (!d.IsMap()) return fail(where(path, d.Mark().line + 1, "'depth' must be a map"));
    depth_line = d.Mark().line + 1;
    if (auto e = read_keys(path, d, depth); !e.empty()) return fail(e);
  }
  auto& cal = r.calibration;
  if (auto e = complete(path, color_line, "colour", base, color, cal.color, cal.color_distortion); !e.empty())
    return fail(e);
  if (auto e = complete(path, depth_line, "depth", base, depth, cal.depth, cal.depth_distortion); !e.empty())
    return fail(e);
  auto opt_num = [&](const char* key, std::optional<double>& out) -> bool {
    if (const YAML::Node n = root[key]) {
      try {
        out = n.as<double>();
      } catch (const YAML::Exception&) {
        r.ok = false;
        r.error = where(path, n.Mark().line + 1, std::string("'") + key + "' must be a number");
        return false;
      }
    }
    return true;
  };
  if (!opt_num("depth_scale", cal.depth_scale) || !opt_num("rms_px", cal.color_rms_px) ||
      !opt_num("depth_rms_px", cal.depth_rms_px) || !opt_num("stereo_rms_px", cal.stereo_rms_px))
    return r;
  if (cal.depth_scale && *cal.depth_scale <= 0)
    return fail(where(path, root["depth_scale"].Mark().line + 1, "'depth_scale' must be positive"));
  if (const YAML::Node t = root["T_color_depth"]) {
    std::vector<double> m;
    try {
      m = t.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
    }
    if (m.size() != 16 && m.size() != 12)
      return fail(where(path, t.Mark().line + 1,
                        "'T_color_depth' must be 16 (or 12) numbers, a row-major 4x4 (3x4)"));
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    for (std::size_t k = 0; k < m.size(); ++k) M(static_cast<int>(k / 4), static_cast<int>(k % 4)) = m[k];
    Eigen::Isometry3d T;
    T.matrix() = M;
    cal.T_color_depth = T;
  }
  return r;
}

IoResult write_camera_yaml(const std::string& path, const CameraCalibration& c, const std::string& comment) {
  std::ostringstream out;
  if (!comment.empty()) {
    std::istringstream cs(comment);
    std::string l;
    while (std::getline(cs, l)) out << "# " << l << "\n";
  }
  const bool has_depth = c.depth.width > 0;
  const bool has_color = c.color.width > 0;
  out << "# flat keys: the " << (has_depth ? "depth" : "colour")
      << " camera (read for both when a section is absent)\n";
  emit_camera(out, "", has_depth ? c.depth : c.color);
  char buf[128];
  if (c.depth_scale) {
    std::snprintf(buf, sizeof(buf), "depth_scale: %.6f\n", *c.depth_scale);
    out << buf;
  }
  if (has_color) {
    out << "color:\n";
    emit_camera(out, "  ", c.color);
    if (!c.color_distortion.empty()) {
      out << "  distortion: ";
      emit_list(out, c.color_distortion);
      out << "\n";
    }
  }
  if (has_depth) {
    out << "depth:\n";
    emit_camera(out, "  ", c.depth);
    if (!c.depth_distortion.empty()) {
      out << "  distortion: ";
      emit_list(out, c.depth_distortion);
      out << "\n";
    }
  }
  if (c.T_color_depth) {
    std::vector<double> m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) m.push_back(c.T_color_depth->matrix()(i, j));
    out << "T_color_depth: ";
    emit_list(out, m);
    out << "  # depth -> colour, row-major 4x4 [m]\n";
  }
  auto opt = [&](const char* key, const std::optional<double>& v) {
    if (!v) return;
    std::snprintf(buf, sizeof(buf), "%s: %.6f\n", key, *v);
    out << buf;
  };
  opt("rms_px", c.color_rms_px);
  opt("depth_rms_px", c.depth_rms_px);
  opt("stereo_rms_px", c.stereo_rms_px);
  return write_file_atomic(path, out.str());
}

std::optional<PinholeCamera> tum_preset(const std::string& name) {
  // Colour-camera calibration published with the TUM RGB-D benchmark (the depth
  // images of the benchmark are registered to the colour camera).
  if (name == "fr1") return PinholeCamera{640, 480, 517.3, 516.5, 318.6, 255.3};
  if (name == "fr2") return PinholeCamera{640, 480, 520.9, 521.0, 325.1, 249.7};
  if (name == "fr3") return PinholeCamera{640, 480, 535.4, 539.2, 320.1, 247.6};
  return std::nullopt;
}

}  // namespace rgbdflow::io
