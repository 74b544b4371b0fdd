// Plane boundary refinement on a synthetic room frame: 320x240 depth, 1280x960 colour
// (the depth image's pixels are 4x coarser). The refined 3-D vertices must lie closer
// to the true face outlines than the ones traced on the depth labels.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "plane_boundary/algo/plane_boundary.hpp"
#include "planes/algo/plane_extraction.hpp"
#include "rgbdflow/synthetic/render.hpp"

namespace rs = rgbdflow::synth;
namespace rb = rgbdflow::boundary;
namespace rp = rgbdflow::planes;

namespace {

// Distance of a world point to the outline of a rectangular face [m].
double outline_distance(const rs::Face& f, const Eigen::Vector3d& X) {
  const double a = std::abs((X - f.center).dot(f.axis_u)), b = std::abs((X - f.center).dot(f.axis_v));
  if (a <= f.half_u && b <= f.half_v) return std::min(f.half_u - a, f.half_v - b);
  return std::hypot(std::max(a - f.half_u, 0.0), std::max(b - f.half_v, 0.0));
}

}  // namespace

TEST(PlaneBoundary, ColourSegmentsMoveTracedVerticesOntoTheTrueOutline) {
  rs::Sequence seq(rs::SequenceOptions{});
  rs::SensorOptions so = rs::default_sensor(rs::SceneKind::kRoom);
  so.depth_camera = so.depth_camera.scaled(320, 240);
  so.color_camera = so.color_camera.scaled(1280, 960);
  rs::Renderer r(so);
  double raw_sum = 0, ref_sum = 0;
  int n = 0, matched = 0;
  for (int i : {20, 120}) {
    const Eigen::Isometry3d T = seq.T_world_camera(i);
    const rs::Scene scene = seq.scene_at(i);
    cv::Mat face_ids;
    cv::Mat depth = r.exact_depth(scene, so.depth_camera, T, &face_ids);
    depth.setTo(0, depth > 4.0);
    const cv::Mat color = r.render(scene, T, i).color;
    const rgbdflow::PinholeCamera& dc = so.depth_camera;
    rp::ExtractOptions eo;
    eo.rms_c0_m = 0.0005;
    eo.rms_c2 = 0;
    eo.block_px = 6;
    eo.min_inliers = 300;
    const rp::ExtractResult e = rp::extract_planes(depth, {dc.fx, dc.fy, dc.cx, dc.cy}, eo);
    std::vector<rb::PlaneInput> in;
    std::map<int, int> face_of;
    for (std::size_t k = 0; k < e.planes.size(); ++k) {
      in.push_back({static_cast<int>(k + 1), e.planes[k].normal, e.planes[k].d});
      std::map<int, int> votes;
      for (int v = 0; v < depth.rows; ++v)
        for (int u = 0; u < depth.cols; ++u)
          if (e.labels.at<std::uint16_t>(v, u) == k + 1) ++votes[face_ids.at<int>(v, u)];
      int best = 0;
      for (auto [id, c] : votes)
        if (c > best) best = c, face_of[static_cast<int>(k + 1)] = id;
    }
    const rgbdflow::PinholeCamera& cc = so.color_camera;
    const rb::BoundaryResult res =
        rb::refine_boundaries(e.labels, in, {dc.fx, dc.fy, dc.cx, dc.cy}, rb::detect_segments(color),
                              {cc.fx, cc.fy, cc.cx, cc.cy}, so.T_color_depth);
    EXPECT_GT(res.segments, 50);
    matched += res.edges_matched;
    for (const auto& b : res.boundaries) {
      const rs::Face& face = scene.faces[face_of[b.label]];
      for (std::size_t j = 0; j < b.points.size(); ++j) {
        const Eigen::Vector2d& px = b.depth_px[j];
        if (px.x() < 3 || px.y() < 3 || px.x() > dc.width - 4 || px.y() > dc.height - 4)
          continue;  // image border
        const bool refined = b.edge_matched[j] || b.edge_matched[(j + b.points.size() - 1) % b.points.size()];
        const double raw = outline_distance(face, T * b.raw_points[j]);
        if (!refined || raw > 0.05) continue;  // occlusion boundaries are not face outlines
        raw_sum += raw;
        ref_sum += outline_distance(face, T * b.points[j]);
        ++n;
      }
    }
  }
  ASSERT_GE(n, 10);
  EXPECT_GT(matched, 10);
  const double raw_mean = raw_sum / n, ref_mean = ref_sum / n;
  std::printf("outline distance over %d vertices: traced %.2f mm, refined %.2f mm\n", n, 1e3 * raw_mean,
              1e3 * ref_mean);
  EXPECT_LT(ref_mean, 0.7 * raw_mean);
}
