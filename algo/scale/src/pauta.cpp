// Pauta (3-sigma) scale recovery, eqs. 3-5.
#include "rgbdflow/scale/pauta.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

namespace rgbdflow::mapping {

namespace {

double median_of(std::vector<double>& v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return m;
}

double extent_of(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d lo = p.front(), hi = p.front();
  for (const auto& x : p) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  return (hi - lo).norm();
}

// Buckets of subset positions by group (all in one bucket without groups).
std::vector<std::vector<std::size_t>> buckets_of(const std::vector<std::size_t>& subset,
                                                 const std::vector<int>* groups) {
  std::map<int, std::vector<std::size_t>> by;
  for (std::size_t k = 0; k < subset.size(); ++k) by[groups ? (*groups)[subset[k]] : 0].push_back(subset[k]);
  std::vector<std::vector<std::size_t>> out;
  for (auto& [g, v] : by)
    if (v.size() >= 2) out.push_back(std::move(v));
  return out;
}

// Eq. 3 (and its per-axis form, eq. 5) on random pairs of the subset, both points of a
// pair from the same group (one keyframe pair: one camera frame); all pairs when there
// are fewer than num_ratios of them.
void draw_ratios(const std::vector<Eigen::Vector3d>& sfm, const std::vector<Eigen::Vector3d>& depth,
                 const std::vector<std::size_t>& subset, const std::vector<int>* groups,
                 const PautaOptions& o, double min_d, std::vector<double>& iso,
                 std::vector<double> (&ax)[3]) {
  iso.clear();
  for (auto& a : ax) a.clear();
  const auto add_pair = [&](std::size_t i, std::size_t j) {
    const Eigen::Vector3d ds = sfm[i] - sfm[j];
    const Eigen::Vector3d dd = depth[i] - depth[j];
    if (!ds.allFinite() || !dd.allFinite()) return;
    const double ns = ds.norm();
    if (ns > min_d) iso.push_back(dd.norm() / ns);
    if (o.per_axis) {
      for (int a = 0; a < 3; ++a) {
        if (std::abs(ds[a]) > min_d) ax[a].push_back(std::abs(dd[a]) / std::abs(ds[a]));
      }
    }
  };
  const auto buckets = buckets_of(subset, groups);
  std::size_t all_pairs = 0, points = 0;
  for (const auto& b : buckets) {
    all_pairs += b.size() * (b.size() - 1) / 2;
    points += b.size();
  }
  if (all_pairs <= static_cast<std::size_t>(o.num_ratios)) {
    for (const auto& b : buckets)
      for (std::size_t i = 0; i < b.size(); ++i)
        for (std::size_t j = i + 1; j < b.size(); ++j) add_pair(b[i], b[j]);
    return;
  }
  // Pick a point uniformly (so a bucket by its size), then a partner in its bucket.
  std::vector<std::size_t> owner;
  owner.reserve(points);
  for (std::size_t k = 0; k < buckets.size(); ++k) owner.insert(owner.end(), buckets[k].size(), k);
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, points - 1);
  const std::size_t want = static_cast<std::size_t>(o.num_ratios);
  for (std::size_t attempt = 0; iso.size() < want && attempt < 20 * want; ++attempt) {
    const auto& b = buckets[owner[pick(rng)]];
    std::uniform_int_distribution<std::size_t> in(0, b.size() - 1);
    const std::size_t i = in(rng), j = in(rng);
    if (i != j) add_pair(b[i], b[j]);
  }
}

// Points whose median relative ratio deviation from `scale` (over random partners of
// their group) passes the 3-sigma rule: an outlier point spoils every pair it is in.
std::vector<std::size_t> consistent_points(const std::vector<Eigen::Vector3d>& sfm,
                                           const std::vector<Eigen::Vector3d>& depth,
                                           const std::vector<int>* groups, double scale,
                                           const PautaOptions& o, double min_d) {
  const std::size_t n = sfm.size();
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  std::mt19937_64 rng(o.seed ^ 0x9E3779B97F4A7C15ull);
  std::vector<double> score(n, std::numeric_limits<double>::infinity());
  std::vector<double> dev;
  for (const auto& b : buckets_of(all, groups)) {
    std::uniform_int_distribution<std::size_t> pick(0, b.size() - 1);
    for (std::size_t i : b) {
      dev.clear();
      for (int k = 0; k < 4 * o.partners_per_point && static_cast<int>(dev.size()) < o.partners_per_point;
           ++k) {
        const std::size_t j = b[pick(rng)];
        if (j == i) continue;
        const double ns = (sfm[i] - sfm[j]).norm();
        if (!(ns > min_d)) continue;
        const double ratio = (depth[i] - depth[j]).norm() / ns;
        if (std::isfinite(ratio)) dev.push_back(std::abs(ratio / scale - 1.0));
      }
      if (dev.size() >= 3) score[i] = median_of(dev);
    }
  }
  std::vector<double> kept;
  for (double s : score)
    if (std::isfinite(s)) kept.push_back(s);
  if (kept.size() < 3) return {};
  // One-sided: the rule's median/sigma of the scores, iterated until stable.
  double limit = 0;
  for (int it = 0; it < o.max_iterations; ++it) {
    std::vector<double> tmp = kept;
    const double med = median_of(tmp);
    double ss = 0;
    for (double v : kept) ss += (v - med) * (v - med);
    limit = med + o.sigma_factor * std::sqrt(ss / static_cast<double>(kept.size()));
    const auto end = std::remove_if(kept.begin(), kept.end(), [&](double v) { return v > limit; });
    if (end == kept.end()) break;
    kept.erase(end, kept.end());
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
    if (score[i] <= limit) out.push_back(i);
  return out;
}

}  // namespace

PautaSet pauta_filter(std::vector<double> values, double sigma_factor, int max_iterations) {
  PautaSet out;
  out.ratios = static_cast<int>(values.size());
  if (values.empty()) return out;
  std::vector<double> scratch;
  double med = 0, sigma = 0;
  while (true) {
    scratch = values;
    med = median_of(scratch);
    double ss = 0;
    for (double v : values) ss += (v - med) * (v - med);
    sigma = std::sqrt(ss / static_cast<double>(values.size()));
    ++out.iterations;
    // Eq. 4: |S_i - median| > 3 sigma is an outlier.
    const double limit = sigma_factor * sigma;
    const auto end =
        std::remove_if(values.begin(), values.end(), [&](double v) { return std::abs(v - med) > limit; });
    const bool removed = end != values.end();
    values.erase(end, values.end());
    if (!removed || values.empty() || out.iterations >= max_iterations) break;
  }
  double sum = 0;
  for (double v : values) sum += v;
  out.inliers = static_cast<int>(values.size());
  out.scale = values.empty() ? 0.0 : sum / static_cast<double>(values.size());
  out.median = med;
  out.sigma = sigma;
  return out;
}

PautaResult estimate_scale(const std::vector<Eigen::Vector3d>& sfm, const std::vector<Eigen::Vector3d>& depth,
                           const PautaOptions& o, const std::vector<int>* groups) {
  if (sfm.size() != depth.size()) throw std::invalid_argument("estimate_scale: sfm and depth differ in size");
  if (groups && groups->size() != sfm.size())
    throw std::invalid_argument("estimate_scale: groups differ in size");
  if (o.num_ratios < 1 || o.sigma_factor <= 0) throw std::invalid_argument("estimate_scale: bad options");
  PautaResult r;
  const std::size_t n = sfm.size();
  if (n < 3) {
    r.status = "need at least 3 tie points, got " + std::to_string(n);
    return r;
  }
  const double extent = extent_of(sfm);
  const double min_d = o.min_sfm_distance * extent;
  if (!(extent > 0) || !std::isfinite(extent)) {
    r.status = "all " + std::to_string(n) + " SFM points coincide (or are not finite): no scale information";
    return r;
  }

  std::vector<std::size_t> subset(n);
  for (std::size_t i = 0; i < n; ++i) subset[i] = i;
  r.points_in = static_cast<int>(n);
  std::vector<double> iso;
  std::vector<double> ax[3];
  draw_ratios(sfm, depth, subset, groups, o, min_d, iso, ax);
  if (iso.size() < 3) {
    r.status = "only " + std::to_string(iso.size()) + " usable point pairs (SFM points too close together)";
    return r;
  }
  if (o.reject_points && n >= 8) {
    const double s0 = pauta_filter(iso, o.sigma_factor, o.max_iterations).scale;
    if (s0 > 0) {
      subset = consistent_points(sfm, depth, groups, s0, o, min_d);
      if (subset.size() >= 3 && subset.size() < n) draw_ratios(sfm, depth, subset, groups, o, min_d, iso, ax);
    }
  }
  r.points_kept = static_cast<int>(subset.size());

  const auto judge = [&](const PautaSet& s, const char* what) -> std::string {
    if (s.inliers < 3) return std::string(what) + ": no consistent ratios survived the 3-sigma rule";
    if (s.inliers < o.min_inlier_share * s.ratios)
      return std::string(what) + ": only " + std::to_string(s.inliers) + " of " + std::to_string(s.ratios) +
             " ratios are inliers (no consensus; are the pairs mostly outliers?)";
    if (!(s.scale > 0)) return std::string(what) + ": scale is not positive";
    if (s.sigma > o.max_relative_sigma * s.scale)
      return std::string(what) +
             ": inlier ratios spread too widely (sigma/scale = " + std::to_string(s.sigma / s.scale) +
             "); no consistent scale";
    return {};
  };

  r.isotropic = pauta_filter(std::move(iso), o.sigma_factor, o.max_iterations);
  r.scale = r.isotropic.scale;
  if (std::string why = judge(r.isotropic, "isotropic scale"); !why.empty()) {
    r.status = why;
    return r;
  }
  r.scale_xyz.setConstant(r.scale);
  if (o.per_axis) {
    static const char* kNames[3] = {"scale X", "scale Y", "scale Z"};
    for (int a = 0; a < 3; ++a) {
      if (ax[a].size() < 3) {
        r.status = std::string(kNames[a]) + ": the SFM points have no spread along this axis";
        return r;
      }
      r.axis[a] = pauta_filter(std::move(ax[a]), o.sigma_factor, o.max_iterations);
      if (std::string why = judge(r.axis[a], kNames[a]); !why.empty()) {
        r.status = why;
        return r;
      }
      r.scale_xyz[a] = r.axis[a].scale;
    }
  }
  r.valid = true;
  r.status = "ok";
  return r;
}

}  // namespace rgbdflow::mapping
