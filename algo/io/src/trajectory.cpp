// TUM trajectory files, timestamp association (associate.py) and pose interpolation.
#include "rgbdflow/io/trajectory.hpp"

#include "rgbdflow/io/atomic_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "tokenize.hpp"

namespace rgbdflow::io {

std::vector<std::string> split_fields(const std::string& line) {
  std::string s = line;
  for (char& c : s)
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  std::istringstream ls(s);
  std::vector<std::string> out;
  std::string w;
  while (ls >> w) out.push_back(w);
  return out;
}

bool parse_double(const std::string& s, double& v) {
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(v);
}

bool is_blank_or_comment(const std::string& line) {
  for (char c : line) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

TrajectoryReadResult read_tum_trajectory(const std::string& path, const TrajectoryReadOptions& options) {
  TrajectoryReadResult r;
  std::ifstream in(path);
  if (!in) {
    r.ok = false;
    r.error = where(path, 0, std::filesystem::exists(path) ? "cannot open for reading" : "no such file");
    return r;
  }
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_blank_or_comment(line)) continue;
    const auto f = split_fields(line);
    std::string problem;
    double v[8];
    if (f.size() != 8) {
      problem =
          "expected 8 numbers 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(f.size()) + " fields";
    } else {
      for (int k = 0; k < 8 && problem.empty(); ++k)
        if (!parse_double(f[k], v[k]))
          problem = "field " + std::to_string(k + 1) + " '" + f[k] + "' is not a finite number";
    }
    if (problem.empty()) {
      Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
      if (q.norm() < 1e-9)
        problem = "quaternion is zero";
      else if (options.require_sorted && !r.poses.empty() && v[0] <= r.poses.back().stamp_s)
        problem = "timestamps not strictly increasing (" + f[0] + " after line " +
                  std::to_string(r.lines.back()) + ")";
      if (problem.empty()) {
        TimedPose p;
        p.stamp_s = v[0];
        p.T_world_camera.linear() = q.normalized().toRotationMatrix();
        p.T_world_camera.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
        r.poses.push_back(p);
        r.lines.push_back(line_no);
        continue;
      }
    }
    // Unsorted timestamps are never skippable: the file is wrong as a whole.
    const bool fatal = !options.skip_malformed || problem.rfind("timestamps", 0) == 0;
    if (fatal) {
      r.ok = false;
      r.error = where(path, line_no, problem);
      return r;
    }
    r.warnings.push_back(where(path, line_no, problem + " (line skipped)"));
  }
  return r;
}

std::string format_tum_line(const TimedPose& pose) {
  Eigen::Quaterniond q(pose.T_world_camera.rotation());
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // same rotation; qw >= 0 reads better
  const Eigen::Vector3d t = pose.T_world_camera.translation();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f", pose.stamp_s, t.x(), t.y(),
                t.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

IoResult write_tum_trajectory(const std::string& path, const std::vector<TimedPose>& poses,
                              const std::string& comment) {
  return write_file_atomic(path, [&](std::ostream& out) {
    if (!comment.empty()) {
      std::istringstream cs(comment);
      std::string l;
      while (std::getline(cs, l)) out << "# " << l << "\n";
    }
    out << "# timestamp tx ty tz qx qy qz qw\n";
    for (const auto& p : poses) out << format_tum_line(p) << "\n";
  });
}

std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<double>& first,
                                                           const std::vector<double>& second, double offset_s,
                                                           double max_difference_s) {
  // Candidate pairs within the window, found through a sorted copy of `second`
  // (same set as associate.py's all-pairs scan).
  std::vector<std::size_t> order(second.size());
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return second[a] < second[b]; });
  std::vector<double> sorted_b(order.size());
  for (std::size_t j = 0; j < order.size(); ++j) sorted_b[j] = second[order[j]] + offset_s;

  std::vector<std::tuple<double, double, double, std::size_t, std::size_t>> cand;  // diff, a, b, i, j
  for (std::size_t i = 0; i < first.size(); ++i) {
    const double a = first[i];
    auto lo = std::lower_bound(sorted_b.begin(), sorted_b.end(), a - max_difference_s);
    for (auto it = lo; it != sorted_b.end() && *it <= a + max_difference_s; ++it) {
      const std::size_t j = order[static_cast<std::size_t>(it - sorted_b.begin())];
      const double diff = std::abs(a - (second[j] + offset_s));
      if (diff < max_difference_s) cand.emplace_back(diff, a, second[j], i, j);
    }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<bool> used_a(first.size(), false), used_b(second.size(), false);
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  for (const auto& [diff, a, b, i, j] : cand) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = true;
    matches.emplace_back(i, j);
  }
  std::sort(matches.begin(), matches.end(), [&](const auto& x, const auto& y) {
    return std::tie(first[x.first], second[x.second]) < std::tie(first[y.first], second[y.second]);
  });
  return matches;
}

std::optional<Eigen::Isometry3d> interpolate_pose(const std::vector<TimedPose>& sorted, double t_s,
                                                  double tolerance_s, double max_gap_s) {
  if (sorted.empty()) return std::nullopt;
  if (t_s <= sorted.front().stamp_s) {
    if (sorted.front().stamp_s - t_s <= tolerance_s) return sorted.front().T_world_camera;
    return std::nullopt;
  }
  if (t_s >= sorted.back().stamp_s) {
    if (t_s - sorted.back().stamp_s <= tolerance_s) return sorted.back().T_world_camera;
    return std::nullopt;
  }
  const auto it = std::upper_bound(sorted.begin(), sorted.end(), t_s,
                                   [](double t, const TimedPose& p) { return t < p.stamp_s; });
  const TimedPose& b = *it;
  const TimedPose& a = *(it - 1);
  const double dt = b.stamp_s - a.stamp_s;
  if (max_gap_s > 0 && dt > max_gap_s) return std::nullopt;
  const double w = dt > 0 ? (t_s - a.stamp_s) / dt : 0.0;
  const Eigen::Quaterniond qa(a.T_world_camera.rotation()), qb(b.T_world_camera.rotation());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(w, qb).toRotationMatrix();
  T.translation() = (1 - w) * a.T_world_camera.translation() + w * b.T_world_camera.translation();
  return T;
}

}  // namespace rgbdflow::io
