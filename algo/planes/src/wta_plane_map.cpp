// Winner-take-all map of planes (see wta_plane_map.hpp).
#include "rgbdflow/planes/wta_plane_map.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "rgbdflow/planes/plane_fit.hpp"

namespace rgbdflow::planes {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr std::int64_t kBias = 1 << 30;
std::uint64_t pack(std::int64_t a, std::int64_t b) {
  return (static_cast<std::uint64_t>(a + kBias) << 32) | static_cast<std::uint64_t>(b + kBias);
}
std::int64_t unpack_a(std::uint64_t k) { return static_cast<std::int64_t>(k >> 32) - kBias; }
std::int64_t unpack_b(std::uint64_t k) { return static_cast<std::int64_t>(k & 0xffffffffu) - kBias; }
}  // namespace

void WtaPlaneMap::set_plane(Plane& p, const Eigen::Vector3d& n, double d) {
  p.normal = n.normalized();
  p.d = d;
  // Basis: the world axis least aligned with n, made orthogonal (stable across frames).
  Eigen::Vector3d a = Eigen::Vector3d::UnitX();
  if (std::abs(p.normal.x()) > 0.7) a = Eigen::Vector3d::UnitY();
  p.u = (a - a.dot(p.normal) * p.normal).normalized();
  p.v = p.normal.cross(p.u);
  p.origin = -p.d * p.normal;
}

std::uint64_t WtaPlaneMap::key(const Plane& p, const Eigen::Vector3d& x) const {
  const Eigen::Vector3d q = x - p.origin;
  return pack(static_cast<std::int64_t>(std::floor(q.dot(p.u) / o_.cell_m)),
              static_cast<std::int64_t>(std::floor(q.dot(p.v) / o_.cell_m)));
}

std::vector<Eigen::Vector3f> WtaPlaneMap::cell_centres(const Plane& p) const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(p.cells.size());
  for (std::uint64_t k : p.cells) {
    const double a = (static_cast<double>(unpack_a(k)) + 0.5) * o_.cell_m;
    const double b = (static_cast<double>(unpack_b(k)) + 0.5) * o_.cell_m;
    out.push_back((p.origin + a * p.u + b * p.v).cast<float>());
  }
  return out;
}

WtaInsertResult WtaPlaneMap::insert(const WorldPlaneObservation& obs) {
  WtaInsertResult r;
  if (obs.samples.empty()) return r;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& s : obs.samples) c += s.cast<double>();
  c /= static_cast<double>(obs.samples.size());
  const double cos_max = std::cos(o_.match_angle_deg * kDeg);
  int best = -1;
  std::size_t best_overlap = 0;
  for (int i = 0; i < static_cast<int>(planes_.size()); ++i) {
    const Plane& p = planes_[i];
    if (std::abs(p.normal.dot(obs.normal)) < cos_max) continue;
    if (std::abs(p.normal.dot(c) + p.d) > o_.match_offset_m) continue;
    std::unordered_set<std::uint64_t> seen;
    std::size_t overlap = 0;
    for (const auto& s : obs.samples) {
      const std::uint64_t k = key(p, s.cast<double>());
      if (seen.insert(k).second && p.cells.count(k)) ++overlap;
    }
    if (overlap > best_overlap) best = i, best_overlap = overlap;
  }
  if (best >= 0 && static_cast<int>(best_overlap) >= o_.min_overlap_cells) {
    Plane& p = planes_[best];
    r.map_plane = best;
    r.matched = true;
    r.overlap_m2 = static_cast<double>(best_overlap) * o_.cell_m * o_.cell_m;
    double sq = 0;
    for (const auto& s : obs.samples) {
      const double e = p.normal.dot(s.cast<double>()) + p.d;
      sq += e * e;
    }
    r.map_rms_m = std::sqrt(sq / static_cast<double>(obs.samples.size()));
    r.fitness = flatness(r.overlap_m2, r.map_rms_m, o_.min_error_m);
    ++p.observations;
    if (obs.flatness > p.flatness) {
      // The flatter observation wins: its plane replaces the map plane's; the old
      // cells are projected onto it.
      const std::vector<Eigen::Vector3f> old = cell_centres(p);
      const Eigen::Vector3d n = p.normal.dot(obs.normal) < 0 ? -obs.normal : obs.normal;
      const double d = p.normal.dot(obs.normal) < 0 ? -obs.d : obs.d;
      set_plane(p, n, d);
      p.cells.clear();
      for (const auto& x : old) p.cells.insert(key(p, x.cast<double>()));
      p.flatness = obs.flatness;
      p.rms_m = obs.rms_m;
      p.source_index = obs.index;
      r.won = true;
    }
    for (const auto& s : obs.samples) p.cells.insert(key(p, s.cast<double>()));
    return r;
  }
  Plane p;
  set_plane(p, obs.normal, obs.d);
  p.flatness = obs.flatness;
  p.rms_m = obs.rms_m;
  p.source_index = obs.index;
  p.observations = 1;
  for (const auto& s : obs.samples) p.cells.insert(key(p, s.cast<double>()));
  planes_.push_back(std::move(p));
  r.map_plane = static_cast<int>(planes_.size()) - 1;
  r.won = true;
  return r;
}

}  // namespace rgbdflow::planes
