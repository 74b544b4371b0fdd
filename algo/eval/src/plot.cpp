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

  // Layout: legend band on top, plot area framed, tick labels left of and below it.
  const int legend_h = 110, left = 72, right = 24, top = legend_h + 16, bottom = 44;
  const int plot_w = std::max(width_px - left - right, 10), plot_h = std::max(height_px - top - bottom, 10);
  const double range_x = std::max(hi[ax] - lo[ax], 1e-6), range_y = std::max(hi[ay] - lo[ay], 1e-6);
  const double s = 0.94 * std::min(plot_w / range_x, plot_h / range_y);  // equal scale on both axes [px/m]
  const double cx = 0.5 * (lo[ax] + hi[ax]), cy = 0.5 * (lo[ay] + hi[ay]);
  const cv::Point2d centre(left + plot_w / 2.0, top + plot_h / 2.0);
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(std::lround(centre.x + s * (p[ax] - cx))),
                     static_cast<int>(std::lround(centre.y - s * (p[ay] - cy))));
  };
  // The world range the plot area shows (wider than the data along one axis).
  const double view_x0 = cx - (plot_w / 2.0) / s, view_x1 = cx + (plot_w / 2.0) / s;
  const double view_y0 = cy - (plot_h / 2.0) / s, view_y1 = cy + (plot_h / 2.0) / s;

  cv::Mat img(height_px, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area(left, top, plot_w, plot_h);
  // Grid over the whole plot area, both axes, one round spacing [m]; dark tick labels.
  const double view_span = std::max(view_x1 - view_x0, view_y1 - view_y0);
  double step = std::pow(10.0, std::floor(std::log10(view_span)));
  if (view_span / step < 2.5)
    step /= 5;
  else if (view_span / step < 5)
    step /= 2;
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  const cv::Scalar kGrid(215, 215, 215), kTick(40, 40, 40);
  auto label = [&](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.*f", decimals, std::abs(v) < 0.5 * step ? 0.0 : v);
    return std::string(b);
  };
  for (double g = std::ceil(view_x0 / step) * step; g <= view_x1; g += step) {
    const int x = px(Eigen::Vector3d::Unit(ax) * g + Eigen::Vector3d::Unit(ay) * cy).x;
    if (x < area.x || x > area.x + area.width) continue;
    cv::line(img, {x, area.y}, {x, area.y + area.height}, kGrid, 1);
    const std::string t = label(g);
    int base = 0;
    const cv::Size ts = cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    cv::putText(img, t, {x - ts.width / 2, area.y + area.height + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTick,
                1, cv::LINE_AA);
  }
  for (double g = std::ceil(view_y0 / step) * step; g <= view_y1; g += step) {
    const int y = px(Eigen::Vector3d::Unit(ax) * cx + Eigen::Vector3d::Unit(ay) * g).y;
    if (y < area.y || y > area.y + area.height) continue;
    cv::line(img, {area.x, y}, {area.x + area.width, y}, kGrid, 1);
    const std::string t = label(g);
    int base = 0;
    const cv::Size ts = cv::getTextSize(t, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    cv::putText(img, t, {area.x - ts.width - 8, y + ts.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTick, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, area, cv::Scalar(120, 120, 120), 1);
  char axes[64];
  std::snprintf(axes, sizeof(axes), "%c [m]", names[ax]);
  cv::putText(img, axes, {area.x + area.width - 44, height_px - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTick, 1,
              cv::LINE_AA);
  std::snprintf(axes, sizeof(axes), "%c [m]", names[ay]);
  cv::putText(img, axes, {6, area.y - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTick, 1, cv::LINE_AA);

  // Drawing order, so that both stay visible where they agree: the error segments
  // (thin, light) at the bottom, the ground truth as a wide pale band, the estimate as
  // a thin line on top, each segment coloured by its pose error (colour bar below).
  const std::size_t n = ate.gt_xyz.size();
  std::vector<double> err(n);
  for (std::size_t k = 0; k < n; ++k) err[k] = (ate.gt_xyz[k] - ate.est_xyz_aligned[k]).norm();
  const double err_max = std::max(*std::max_element(err.begin(), err.end()), 1e-9);
  cv::Mat ramp(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::applyColorMap(ramp, lut, cv::COLORMAP_TURBO);
  auto err_colour = [&](double e) {
    const int i = std::clamp(static_cast<int>(std::lround(255.0 * e / err_max)), 0, 255);
    const cv::Vec3b c = lut.at<cv::Vec3b>(0, i);
    return cv::Scalar(c[0], c[1], c[2]);
  };
  cv::Mat plot = img(area);
  const cv::Point off(-area.x, -area.y);
  const cv::Scalar kErr(190, 190, 235), kGt(160, 215, 160);
  for (std::size_t k = 0; k < n; ++k)
    cv::line(plot, px(ate.gt_xyz[k]) + off, px(ate.est_xyz_aligned[k]) + off, kErr, 1, cv::LINE_AA);
  for (std::size_t k = 1; k < n; ++k)
    cv::line(plot, px(ate.gt_xyz[k - 1]) + off, px(ate.gt_xyz[k]) + off, kGt, 7, cv::LINE_AA);
  for (std::size_t k = 1; k < n; ++k)
    cv::line(plot, px(ate.est_xyz_aligned[k - 1]) + off, px(ate.est_xyz_aligned[k]) + off,
             err_colour(0.5 * (err[k - 1] + err[k])), 2, cv::LINE_AA);
  cv::circle(plot, px(ate.gt_xyz.front()) + off, 6, cv::Scalar(40, 120, 40), 2, cv::LINE_AA);  // start

  // Legend.
  cv::rectangle(img, {0, 0}, {width_px, legend_h}, cv::Scalar(245, 245, 245), cv::FILLED);
  cv::putText(img, title, {12, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char b[256];
  std::snprintf(b, sizeof(b),
                "ATE (%s, scale %.4f): RMSE %.4f m  mean %.4f m  median %.4f m  max %.4f m  (%zu poses)",
                alignment_name(ate.alignment), ate.T_gt_est.scale, ate.stats.rmse, ate.stats.mean,
                ate.stats.median, ate.stats.max, ate.stats.count);
  cv::putText(img, b, {12, 50}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  auto entry = [&](int x, const cv::Scalar& c, int thickness, const char* text) {
    cv::line(img, {x, 80}, {x + 30, 80}, c, thickness, cv::LINE_AA);
    cv::putText(img, text, {x + 38, 85}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  entry(12, kGt, 7, "ground truth");
  entry(170, err_colour(0.0), 2, "estimate (aligned)");
  entry(370, kErr, 1, "error");
  // Colour bar of the estimate: 0 .. max error.
  const int bar_x = 520, bar_w = 180;
  for (int i = 0; i < bar_w; ++i)
    cv::line(img, {bar_x + i, 72}, {bar_x + i, 88}, err_colour(err_max * i / (bar_w - 1)), 1);
  cv::rectangle(img, {bar_x, 72}, {bar_x + bar_w, 88}, cv::Scalar(120, 120, 120), 1);
  cv::putText(img, "0", {bar_x - 14, 85}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTick, 1, cv::LINE_AA);
  std::snprintf(b, sizeof(b), "%.3f m pose error", err_max);
  cv::putText(img, b, {bar_x + bar_w + 8, 85}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kTick, 1, cv::LINE_AA);
  std::snprintf(b, sizeof(b), "top view: %c right, %c up, equal scale", names[ax], names[ay]);
  cv::putText(img, b, {12, 104}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kTick, 1, cv::LINE_AA);

  std::vector<uchar> png;
  try {
    if (!cv::imencode(".png", img, png)) return io::IoResult::failure(path + ": cannot encode PNG");
  } catch (const cv::Exception& e) {
    return io::IoResult::failure(path + ": cannot encode PNG: " + e.what());
  }
  return io::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace rgbdflow::eval
