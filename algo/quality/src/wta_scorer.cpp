// Winner-take-all scoring of a stream of frames (see wta_scorer.hpp).
#include "rgbdflow/quality/wta_scorer.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "rgbdflow/planes/plane_fit.hpp"

namespace rgbdflow::wta {

WtaScorer::WtaScorer(const SharpnessOptions& sharpness, const GateOptions& gate,
                     const planes::WtaMapOptions& map)
    : sharp_(sharpness), gate_(gate), map_(map) {}

ScoredFrame WtaScorer::score(const cv::Mat& color, const Planes* pl, const Eigen::Isometry3d* T_world_camera,
                             std::uint64_t index) {
  const double sharpness = spectral_sharpness(color, sharp_);
  std::optional<std::vector<PlaneArea>> areas;
  if (pl) {
    areas.emplace();
    for (const auto& p : pl->planes) areas->push_back({p.area_m2, p.rms_m, p.centroid.z()});
  }
  const FrameQuality fq = gate_.evaluate(sharpness, areas);
  ScoredFrame out;
  out.quality = {fq.score, fq.sharpness, fq.flatness_m, 0.0, fq.gated, fq.status};
  out.planes.index = index;
  const bool insert = T_world_camera && !fq.gated;
  double overlap = 0, overlap_sq = 0;
  static const std::vector<Plane> kNone;
  for (const auto& p : pl ? pl->planes : kNone) {
    PlaneQuality r;
    r.label = p.label;
    r.area_m2 = p.area_m2;
    r.rms_m = p.rms_m;
    r.flatness = planes::flatness(p.area_m2, p.rms_m);
    if (insert) {
      // World plane of this observation: n_w = R n, d_w = d - n_w . t.
      const Eigen::Isometry3d& T = *T_world_camera;
      planes::WorldPlaneObservation o;
      o.normal = T.linear() * p.normal;
      o.d = p.d - o.normal.dot(T.translation());
      o.flatness = r.flatness;
      o.rms_m = p.rms_m;
      o.index = index;
      const Eigen::Isometry3f Tf = T.cast<float>();
      for (const auto& s : p.samples) o.samples.push_back(Tf * s);
      const planes::WtaInsertResult w = map_.insert(o);
      r.map_plane = w.matched ? w.map_plane : -1;
      r.overlap_m2 = w.overlap_m2;
      r.map_rms_m = w.map_rms_m;
      r.fitness = w.fitness;
      r.won = w.won;
      overlap += w.overlap_m2;
      overlap_sq += w.overlap_m2 * w.map_rms_m * w.map_rms_m;
    }
    out.planes.planes.push_back(r);
  }
  if (overlap > 0) out.quality.fitness = planes::flatness(overlap, std::sqrt(overlap_sq / overlap));
  if (insert) ++map_frames_;
  return out;
}

PlaneMap WtaScorer::map() const {
  PlaneMap m;
  m.cell_m = map_.options().cell_m;
  m.revision = map_frames_;
  for (const auto& p : map_.planes())
    m.planes.push_back({p.normal, p.d, p.flatness, p.rms_m, p.source_index, p.observations, map_.area_m2(p),
                        map_.cell_centres(p)});
  return m;
}

PointCloud WtaScorer::map_cloud() const {
  PointCloud cloud;
  for (std::size_t i = 0; i < map_.planes().size(); ++i) {
    const std::uint64_t h = i * 0x9E3779B97F4A7C15ull;
    const std::array<std::uint8_t, 3> rgb{static_cast<std::uint8_t>(64 + (h >> 56) % 192),
                                          static_cast<std::uint8_t>(64 + (h >> 48) % 192),
                                          static_cast<std::uint8_t>(64 + (h >> 40) % 192)};
    for (const auto& x : map_.cell_centres(map_.planes()[i])) {
      cloud.points.push_back(x);
      cloud.normals.push_back(map_.planes()[i].normal.cast<float>());
      cloud.colors.push_back(rgb);
    }
  }
  return cloud;
}

}  // namespace rgbdflow::wta
