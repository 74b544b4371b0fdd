// PairRefiner: a stereo pair's relative pose refined from its images (see pair_refine.hpp).
#include "rgbdflow/stereo/pair_refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <vector>

#include "rgbdflow/features/matching.hpp"
#include "rgbdflow/features/sift.hpp"
#include "rgbdflow/sfm/five_point.hpp"

namespace rgbdflow::stereo {

namespace {

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

struct PairRefiner::Features {
  std::vector<Eigen::Vector3d> normalised;  ///< K^-1 (u, v, 1) of each keypoint
  cv::Mat descriptors;
  std::unique_ptr<colour::DescriptorIndex> index;
};

struct PairRefiner::Detector {
  explicit Detector(const PairRefineOptions& o) : sift(options(o)) {}
  static colour::SiftOptions options(const PairRefineOptions& o) {
    colour::SiftOptions s;
    s.n_features = o.n_features;
    s.first_octave = o.first_octave;
    s.image_scale = o.image_scale;
    return s;
  }
  colour::SiftDetector sift;
  colour::MatchOptions match = match_options();
  static colour::MatchOptions match_options() {
    colour::MatchOptions m;  // FLANN, ratio 0.8, mutual
    m.kd_trees = 1;          // one randomised tree: the main job's matcher setting
    return m;
  }
};

PairRefiner::PairRefiner(const PairRefineOptions& options, std::size_t cached_keyframes)
    : options_(options),
      cached_(std::max<std::size_t>(2, cached_keyframes)),
      detector_(new Detector(options)) {}

PairRefiner::~PairRefiner() = default;

std::shared_ptr<const PairRefiner::Features> PairRefiner::cached(std::uint64_t id) {
  for (auto it = cache_.begin(); it != cache_.end(); ++it)
    if (it->first == id) {
      cache_.splice(cache_.begin(), cache_, it);
      return it->second;
    }
  return nullptr;
}

std::shared_ptr<const PairRefiner::Features> PairRefiner::keep(std::uint64_t id,
                                                               const std::vector<cv::KeyPoint>& keypoints,
                                                               const cv::Mat& descriptors,
                                                               const PinholeCamera& camera) {
  auto f = std::make_shared<Features>();
  // the n_features strongest (a detector's own order otherwise: deterministic)
  std::vector<int> order(keypoints.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  const std::size_t n =
      std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(1, options_.n_features)));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return keypoints[static_cast<std::size_t>(a)].response > keypoints[static_cast<std::size_t>(b)].response;
  });
  order.resize(n);
  const Eigen::Matrix3d Kinv = camera.K().inverse();
  f->normalised.reserve(n);
  f->descriptors.create(static_cast<int>(n), descriptors.cols, descriptors.type());
  for (std::size_t i = 0; i < n; ++i) {
    const cv::KeyPoint& k = keypoints[static_cast<std::size_t>(order[i])];
    f->normalised.push_back(Kinv * Eigen::Vector3d(k.pt.x, k.pt.y, 1.0));
    descriptors.row(order[i]).copyTo(f->descriptors.row(static_cast<int>(i)));
  }
  if (n > 0) f->index = std::make_unique<colour::DescriptorIndex>(f->descriptors, detector_->match);
  std::shared_ptr<const Features> c = std::move(f);
  for (auto it = cache_.begin(); it != cache_.end(); ++it)
    if (it->first == id) {
      cache_.erase(it);
      break;
    }
  cache_.emplace_front(id, c);
  while (cache_.size() > cached_) cache_.pop_back();
  return c;
}

void PairRefiner::add_features(std::uint64_t id, const std::vector<cv::KeyPoint>& keypoints,
                               const cv::Mat& descriptors, const PinholeCamera& camera) {
  if (!keypoints.empty() && descriptors.rows != static_cast<int>(keypoints.size()))
    throw std::invalid_argument("PairRefiner::add_features: one descriptor row per keypoint expected");
  keep(id, keypoints, descriptors, camera);
}

PairRefineResult PairRefiner::refine(std::uint64_t ref_id, const View& ref, std::uint64_t src_id,
                                     const View& src) {
  const double t_start = thread_cpu_ms();
  PairRefineResult r;
  r.T_world_src = src.T_world_camera;
  const auto done = [&](std::string why) {
    r.status = std::move(why);
    r.cpu_ms = thread_cpu_ms() - t_start;
    return r;
  };
  const Eigen::Isometry3d T_src_ref = src.T_world_camera.inverse() * ref.T_world_camera;
  const double baseline = T_src_ref.translation().norm();
  if (!(baseline > 1e-6)) return done("the two keyframes are at the same place");
  const Eigen::Matrix3d R0 = T_src_ref.linear();
  const Eigen::Vector3d t0 = T_src_ref.translation() / baseline;

  auto get = [&](std::uint64_t id, const View& v) {
    if (auto f = cached(id)) return f;
    const colour::SiftResult s = detector_->sift.detect(v.image);
    return keep(id, s.keypoints, s.descriptors, v.camera);
  };
  const std::shared_ptr<const Features> fr = get(ref_id, ref), fs = get(src_id, src);
  if (!fr->index || !fs->index) return done("no SIFT keypoints in one of the images (no texture)");
  const colour::MatchResult m = colour::match_descriptors(*fr->index, fs->descriptors, fs->index.get(),
                                                          fr->descriptors, detector_->match);
  r.matches = static_cast<int>(m.matches.size());

  const double focal = 0.5 * (ref.camera.fx + ref.camera.fy);
  std::vector<Eigen::Vector3d> all1, all2;  // within gate_px of the given poses
  const Eigen::Matrix3d E0 = skew(t0) * R0;
  for (const cv::DMatch& d : m.matches) {
    const Eigen::Vector3d& x1 = fr->normalised[static_cast<std::size_t>(d.trainIdx)];
    const Eigen::Vector3d& x2 = fs->normalised[static_cast<std::size_t>(d.queryIdx)];
    if (colour::sampson_px(E0, x1, x2, focal) <= options_.gate_px) {
      all1.push_back(x1);
      all2.push_back(x2);
    }
  }
  r.candidates = static_cast<int>(all1.size());
  if (r.candidates < options_.min_inliers)
    return done(fmt("%.0f matches within the gate of the given poses, fewer than min_inliers %.0f",
                    r.candidates, options_.min_inliers));

  Eigen::Matrix3d R = R0;
  Eigen::Vector3d t = t0;
  std::vector<Eigen::Vector3d> x1 = all1, x2 = all2;
  const int rounds = std::max(1, options_.rounds);
  for (int round = 0; round < rounds; ++round) {
    std::vector<double> err;
    err.reserve(x1.size());
    const Eigen::Matrix3d E = skew(t) * R;
    for (std::size_t k = 0; k < x1.size(); ++k) err.push_back(colour::sampson_px(E, x1[k], x2[k], focal));
    const double sigma = std::max(0.02, 1.4826 * median(err));
    const colour::RefineResult lm =
        colour::refine_relative_pose(x1, x2, R, t, focal, std::clamp(2.0 * sigma, 0.05, 1.0), 50);
    if (!(lm.R.allFinite() && lm.t.allFinite())) return done("the refinement diverged");
    R = lm.R;
    t = lm.t.normalized();
    // re-select from every candidate under the refined geometry
    const Eigen::Matrix3d Er = skew(t) * R;
    x1.clear();
    x2.clear();
    for (std::size_t k = 0; k < all1.size(); ++k)
      if (colour::sampson_px(Er, all1[k], all2[k], focal) <= options_.inlier_px) {
        x1.push_back(all1[k]);
        x2.push_back(all2[k]);
      }
    if (static_cast<int>(x1.size()) < options_.min_inliers) break;
  }
  r.inliers = static_cast<int>(x1.size());
  const Eigen::Matrix3d Ef = skew(t) * R;
  double ss = 0;
  for (std::size_t k = 0; k < x1.size(); ++k) ss += std::pow(colour::sampson_px(Ef, x1[k], x2[k], focal), 2);
  r.residual_px = x1.empty() ? 0 : std::sqrt(ss / static_cast<double>(x1.size()));
  r.rotation_change_deg = Eigen::AngleAxisd(R * R0.transpose()).angle() * 180.0 / M_PI;
  r.direction_change_deg = std::acos(std::clamp(t.dot(t0), -1.0, 1.0)) * 180.0 / M_PI;
  {
    std::vector<double> g, f;
    for (std::size_t k = 0; k < all1.size(); ++k) {
      g.push_back(colour::sampson_px(E0, all1[k], all2[k], focal));
      f.push_back(colour::sampson_px(Ef, all1[k], all2[k], focal));
    }
    r.given_median_px = median(g);
    r.refined_median_px = median(f);
  }
  if (r.inliers < options_.min_inliers)
    return done(fmt("%.0f inliers after the refinement, fewer than min_inliers %.0f", r.inliers,
                    options_.min_inliers));
  if (!(r.refined_median_px < r.given_median_px))
    return done(
        fmt("the refinement does not fit the matches better than the given poses (median Sampson error "
            "%.3f px given, %.3f px refined)",
            r.given_median_px, r.refined_median_px));
  if (r.rotation_change_deg > options_.max_rotation_deg)
    return done(fmt("the refinement turns the pair by %.2f deg, more than max_rotation_deg %.2f",
                    r.rotation_change_deg, options_.max_rotation_deg));
  if (r.direction_change_deg > options_.max_direction_deg)
    return done(fmt("the refinement turns the baseline by %.2f deg, more than max_direction_deg %.2f",
                    r.direction_change_deg, options_.max_direction_deg));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = baseline * t;
  r.T_world_src = ref.T_world_camera * T.inverse();
  r.refined = true;
  r.cpu_ms = thread_cpu_ms() - t_start;
  return r;
}

PairOutcome refine_and_sweep(PairRefiner& refiner, const SweepOptions& sweep, std::uint64_t ref_id,
                             const View& ref, std::uint64_t src_id, View src) {
  PairOutcome out;
  const std::string pair = "keyframe " + std::to_string(ref_id) + " with " + std::to_string(src_id) + ": ";
  const PairRefineOptions& o = refiner.options();
  if (o.enabled) {
    out.refine = refiner.refine(ref_id, ref, src_id, src);
    if (out.refine.refined) {
      src.T_world_camera = out.refine.T_world_src;
    } else if (o.fallback == RefineFallback::kRefuse) {
      out.warning = pair + "refused, pose not refined: " + out.refine.status;
      return out;
    } else {
      out.warning = pair + "swept at the given poses, not refined: " + out.refine.status;
    }
  }
  out.sweep = plane_sweep(ref, src, sweep);
  if (!out.sweep.ok) out.warning = pair + "refused, " + out.sweep.status;
  return out;
}

}  // namespace rgbdflow::stereo
