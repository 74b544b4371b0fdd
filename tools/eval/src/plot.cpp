// Top-view trajectory plot with OpenCV drawing (no Python, no plotting library).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rgbdflow/eval/eval_report.hpp"
#include "rgbdflow/io/atomic_file.hpp"

namespace rgbdflow::eval {

io::IoResult plot_top_view(const std::string& path, const AteResult& ate, const std::string& title,
                           int width_px, int height_px) {
  if (!ate.ok || ate.gt_xyz.empty())
    return io::IoResult::failure(path + ": nothing to plot (" + ate.error + ")");
  // The plane of largest extent: drop the axis along which the ground truth varies least.
  Eigen::Vector3d lo = ate.gt_xyz[0], hi = ate.gt_xyz[0];
  for (const auto* set : {&ate.gt_xyz, &ate.est_xyz_aligned})
    for (const auto& p : *set) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  Eigen::Vector3d gt_lo = ate.gt_xyz[0], gt_hi = ate.gt_xyz[0];
  for (const auto& p : ate.gt_xyz) {
    gt_lo = gt_lo.cwiseMin(p);
    gt_hi = gt_hi.cwiseMax(p);
  }
  const Eigen::Vector3d ext = gt_hi - gt_lo;
  int drop = 0;
  ext.minCoeff(&drop);
  int ax = (drop == 0) ? 1 : 0;
  int ay = (drop == 2) ? 1 : 2;
  const char* names = "xyz";

  const int margin = 70, legend_h = 110;
  const double span = std::max({hi[ax] - lo[ax], hi[ay] - lo[ay], 1e-6});
  const double sx = (width_px - 2 * margin) / std::max(hi[ax] - lo[ax], 1e-6 * span);
  const double sy = (height_px - 2 * margin - legend_h) / std::max(hi[ay] - lo[ay], 1e-6 * span);
  const double s = std::min(sx, sy);  // equal scale on both axes
  const double cx = 0.5 * (lo[ax] + hi[ax]), cy = 0.5 * (lo[ay] + hi[ay]);
  const cv::Point2d centre(width_px / 2.0, legend_h + (height_px - legend_h) / 2.0);
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(std::lround(centre.x + s * (p[ax] - cx))),
                     static_cast<int>(std::lround(centre.y - s * (p[ay] - cy))));
  };

  cv::Mat img(height_px, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  // Grid with a round spacing and labels in metres.
  double step = std::pow(10.0, std::floor(std::log10(span)));
  if (span / step < 2.5)
    step /= 5;
  else if (span / step < 5)
    step /= 2;
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  for (double g = std::floor(lo[ax] / step) * step; g <= hi[ax] + 1e-12; g += step) {
    const int x = px(Eigen::Vector3d::Unit(ax) * g + Eigen::Vector3d::Unit(ay) * cy).x;
    cv::line(img, {x, legend_h}, {x, height_px}, cv::Scalar(225, 225, 225), 1);
    char b[32];
    std::snprintf(b, sizeof(b), "%.*f", decimals, g);
    cv::putText(img, b, {x + 2, height_px - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(120, 120, 120), 1,
                cv::LINE_AA);
  }
  for (double g = std::floor(lo[ay] / step) * step; g <= hi[ay] + 1e-12; g += step) {
    const int y = px(Eigen::Vector3d::Unit(ax) * cx + Eigen::Vector3d::Unit(ay) * g).y;
    if (y < legend_h) continue;
    cv::line(img, {0, y}, {width_px, y}, cv::Scalar(225, 225, 225), 1);
    char b[32];
    std::snprintf(b, sizeof(b), "%.*f", decimals, g);
    cv::putText(img, b, {4, y - 3}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  }
  const cv::Scalar kGt(40, 160, 40), kEst(200, 80, 30), kErr(60, 60, 230);
  for (std::size_t k = 0; k < ate.gt_xyz.size(); ++k)
    cv::line(img, px(ate.gt_xyz[k]), px(ate.est_xyz_aligned[k]), kErr, 1, cv::LINE_AA);
  for (std::size_t k = 1; k < ate.gt_xyz.size(); ++k) {
    cv::line(img, px(ate.gt_xyz[k - 1]), px(ate.gt_xyz[k]), kGt, 2, cv::LINE_AA);
    cv::line(img, px(ate.est_xyz_aligned[k - 1]), px(ate.est_xyz_aligned[k]), kEst, 2, cv::LINE_AA);
  }
  cv::circle(img, px(ate.gt_xyz.front()), 5, kGt, cv::FILLED, cv::LINE_AA);

  // Legend.
  cv::rectangle(img, {0, 0}, {width_px, legend_h}, cv::Scalar(245, 245, 245), cv::FILLED);
  cv::putText(img, title, {12, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char b[256];
  std::snprintf(b, sizeof(b),
                "ATE (%s, scale %.4f): RMSE %.4f m  mean %.4f m  median %.4f m  max %.4f m  (%zu poses)",
                alignment_name(ate.alignment), ate.T_gt_est.scale, ate.stats.rmse, ate.stats.mean,
                ate.stats.median, ate.stats.max, ate.stats.count);
  cv::putText(img, b, {12, 50}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  auto entry = [&](int x, const cv::Scalar& c, const char* label) {
    cv::line(img, {x, 80}, {x + 30, 80}, c, 2, cv::LINE_AA);
    cv::putText(img, label, {x + 38, 85}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  entry(12, kGt, "ground truth");
  entry(180, kEst, "estimate (aligned)");
  entry(390, kErr, "error");
  std::snprintf(b, sizeof(b), "top view: %c (right) / %c (up) [m]", names[ax], names[ay]);
  cv::putText(img, b, {560, 85}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);

  std::vector<uchar> png;
  try {
    if (!cv::imencode(".png", img, png)) return io::IoResult::failure(path + ": cannot encode PNG");
  } catch (const cv::Exception& e) {
    return io::IoResult::failure(path + ": cannot encode PNG: " + e.what());
  }
  return io::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace rgbdflow::eval
