// Keypoints lifted onto planes and matched as 3-D points (see plane_points.hpp).
#include "rgbdflow/planes/plane_points.hpp"

#include <algorithm>
#include <cmath>

namespace rgbdflow::planes {
namespace {

// The colour ray to X_c, seen from the depth camera, passes in front of a measured
// surface: walk the ray from 0.3 X_c to X_c in ~1 px steps of its depth-image
// projection; occluded when some depth pixel is nearer than the ray point by more than
// tol. (The depth camera may see the plane behind an object that hides it from the
// colour camera: the baseline's parallax.) Missing depth on the way counts as
// occluded: grazing surfaces (e.g. the side of a table) have no depth but still hide
// what is behind them.
bool occluded(const Eigen::Vector3d& X_c, const Eigen::Isometry3d& T_depth_color, const PinholeCamera& dc,
              const cv::Mat& depth, double tol) {
  const Eigen::Vector3d a = T_depth_color * (0.3 * X_c), b = T_depth_color * X_c;
  if (a.z() <= 0) return false;
  const int steps = std::clamp(static_cast<int>((dc.project(b) - dc.project(a)).norm()), 1, 200);
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / steps);
    const Eigen::Vector2d px = dc.project(p);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
    const float z = depth.at<float>(v, u);
    if (!(z > 0) || z < p.z() - tol) return true;
  }
  return false;
}

}  // namespace

LiftedFeatures lift_features(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& descriptors,
                             const PinholeCamera& cc, const Eigen::Isometry3d& T_color_depth,
                             const std::vector<PlaneGeometry>& planes, const cv::Mat& labels,
                             const PinholeCamera& dc, const cv::Mat& depth, const LiftOptions& o) {
  LiftedFeatures out;
  if (labels.empty() || planes.empty()) return out;
  const Eigen::Isometry3d T_depth_color = T_color_depth.inverse();
  // Planes in the colour frame: n_c = R n, d_c = d - n_c . t.
  std::vector<Eigen::Vector3d> nc(planes.size());
  std::vector<double> dcol(planes.size());
  for (std::size_t k = 0; k < planes.size(); ++k) {
    nc[k] = T_color_depth.linear() * planes[k].normal;
    dcol[k] = planes[k].d - nc[k].dot(T_color_depth.translation());
  }
  const int W = labels.cols, H = labels.rows, b = std::max(0, o.border_px);
  std::vector<int> rows;
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const Eigen::Vector3d r((keypoints[i].pt.x - cc.cx) / cc.fx, (keypoints[i].pt.y - cc.cy) / cc.fy, 1.0);
    int best = -1;
    double best_lambda = 1e300;
    Eigen::Vector3d best_p;
    for (std::size_t k = 0; k < planes.size(); ++k) {
      const double den = nc[k].dot(r);
      if (std::abs(den) < 1e-9) continue;
      const double lambda = -dcol[k] / den;
      if (lambda <= 0 || lambda >= best_lambda) continue;
      const Eigen::Vector3d p = T_depth_color * (lambda * r);
      if (p.z() <= 0) continue;
      const int u = static_cast<int>(std::lround(dc.fx * p.x() / p.z() + dc.cx));
      const int v = static_cast<int>(std::lround(dc.fy * p.y() / p.z() + dc.cy));
      if (u - b < 0 || v - b < 0 || u + b >= W || v + b >= H) continue;
      bool on = true;
      for (int y = v - b; on && y <= v + b; ++y)
        for (int x = u - b; on && x <= u + b; ++x) on = labels.at<std::uint16_t>(y, x) == planes[k].label;
      if (!on) continue;
      if (!depth.empty()) {
        const float z = depth.at<float>(v, u);
        if (!(z > 0) || std::abs(z - p.z()) > o.max_depth_residual_m) continue;
        if (occluded(lambda * r, T_depth_color, dc, depth, o.max_depth_residual_m)) continue;
      }
      best = static_cast<int>(k), best_lambda = lambda, best_p = p;
    }
    if (best < 0) continue;
    out.points.push_back(best_p);
    out.plane.push_back(best);
    out.keypoint.push_back(static_cast<int>(i));
    rows.push_back(static_cast<int>(i));
  }
  if (o.max_points > 0 && rows.size() > static_cast<std::size_t>(o.max_points)) {
    std::vector<int> order(rows.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return keypoints[rows[a]].response > keypoints[rows[b]].response; });
    order.resize(static_cast<std::size_t>(o.max_points));
    std::sort(order.begin(), order.end());
    LiftedFeatures kept;
    std::vector<int> kept_rows;
    for (int k : order) {
      kept.points.push_back(out.points[k]);
      kept.plane.push_back(out.plane[k]);
      kept.keypoint.push_back(out.keypoint[k]);
      kept_rows.push_back(rows[k]);
    }
    out = std::move(kept);
    rows = std::move(kept_rows);
  }
  if (!descriptors.empty() && !rows.empty()) {
    out.descriptors.create(static_cast<int>(rows.size()), descriptors.cols, descriptors.type());
    for (std::size_t k = 0; k < rows.size(); ++k)
      descriptors.row(rows[k]).copyTo(out.descriptors.row(static_cast<int>(k)));
  }
  return out;
}

std::vector<PointMatch> match_lifted(const LiftedFeatures& ref, const LiftedFeatures& cur,
                                     const colour::MatchOptions& o) {
  std::vector<PointMatch> out;
  if (ref.descriptors.empty() || cur.descriptors.empty()) return out;
  const colour::DescriptorIndex ri(ref.descriptors, o);
  const colour::DescriptorIndex ci(cur.descriptors, o);
  const colour::MatchResult m = colour::match_descriptors(ri, cur.descriptors, &ci, ref.descriptors, o);
  out.reserve(m.matches.size());
  for (const auto& dm : m.matches) out.push_back({ref.points[dm.trainIdx], cur.points[dm.queryIdx]});
  return out;
}

}  // namespace rgbdflow::planes
