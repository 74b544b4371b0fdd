// Node-layer glue shared by five_point and triangulation: payload types -> the plain
// types of the colour algorithms (intrinsics, pixel lists, colour-depth lookup).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "depth_lookup.hpp"
#include "rgbdflow/types/features.hpp"

namespace rgbdflow::colour {

inline Intrinsics to_intrinsics(const PinholeCamera& c) {
  return {c.width, c.height, c.fx, c.fy, c.cx, c.cy};
}

/// Pixel lists of the matched keypoints, ref and cur, in match order.
inline void matched_pixels(const Matches& m, std::vector<cv::Point2d>& ref_px,
                           std::vector<cv::Point2d>& cur_px) {
  ref_px.clear();
  cur_px.clear();
  ref_px.reserve(m.matches.size());
  cur_px.reserve(m.matches.size());
  for (const auto& x : m.matches) {
    const cv::Point2f a = m.ref->keypoints[static_cast<std::size_t>(x.ref)].pt;
    const cv::Point2f b = m.cur->keypoints[static_cast<std::size_t>(x.cur)].pt;
    ref_px.emplace_back(a.x, a.y);
    cur_px.emplace_back(b.x, b.y);
  }
}

/// The depth of `frame` seen from its colour camera; nullopt without depth.
inline std::optional<ColourDepth> colour_depth(const RgbdFrame* frame, const DepthLookupOptions& o) {
  if (frame == nullptr || frame->depth.empty()) return std::nullopt;
  return ColourDepth(frame->depth, to_intrinsics(frame->depth_camera), to_intrinsics(frame->color_camera),
                     frame->T_color_depth, o);
}

}  // namespace rgbdflow::colour
