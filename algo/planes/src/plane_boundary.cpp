// Plane boundary refinement in the colour image (see plane_boundary.hpp).
#include "rgbdflow/planes/plane_boundary.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::boundary {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Ray (z = 1) through pixel (u, v) intersected with n . X + d = 0; nullopt-like flag.
bool lift(const PinholeCamera& K, double u, double v, const Eigen::Vector3d& n, double d,
          Eigen::Vector3d& X) {
  const Eigen::Vector3d r((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
  const double den = n.dot(r);
  if (std::abs(den) < 1e-9) return false;
  const double t = -d / den;
  if (t <= 0) return false;
  X = t * r;
  return true;
}

// A 2-D line n . x = c, |n| = 1.
struct Line {
  Eigen::Vector2d n;
  double c;
};

bool intersect(const Line& a, const Line& b, Eigen::Vector2d& x) {
  Eigen::Matrix2d A;
  A << a.n.transpose(), b.n.transpose();
  const double det = A.determinant();
  if (std::abs(det) < 1e-9) return false;
  x = A.inverse() * Eigen::Vector2d(a.c, b.c);
  return true;
}

}  // namespace

std::vector<cv::Vec4f> detect_segments(const cv::Mat& color) {
  cv::Mat grey;
  if (color.channels() == 3)
    cv::cvtColor(color, grey, cv::COLOR_BGR2GRAY);
  else
    grey = color;
  std::vector<cv::Vec4f> lines;
  cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
  lsd->detect(grey, lines);
  return lines;
}

BoundaryResult refine_boundaries(const cv::Mat& labels, const std::vector<PlaneInput>& planes,
                                 const PinholeCamera& Kd, const std::vector<cv::Vec4f>& segments,
                                 const PinholeCamera& Kc, const Eigen::Isometry3d& T_cd,
                                 const BoundaryOptions& o) {
  CV_Assert(labels.type() == CV_16UC1);
  BoundaryResult res;
  res.segments = static_cast<int>(segments.size());
  const double cos_max = std::cos(o.max_angle_deg * kDeg);
  const double sin_corner = std::sin(o.min_corner_angle_deg * kDeg);
  for (const PlaneInput& pl : planes) {
    cv::Mat mask = labels == pl.label;
    if (cv::countNonZero(mask) < o.min_region_px) continue;
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::Mat::ones(3, 3, CV_8U));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours.empty()) continue;
    std::size_t big = 0;
    for (std::size_t i = 1; i < contours.size(); ++i)
      if (cv::contourArea(contours[i]) > cv::contourArea(contours[big])) big = i;
    std::vector<cv::Point> poly;
    cv::approxPolyDP(contours[big], poly, o.approx_eps_px, true);
    if (poly.size() < 3) continue;

    Boundary b;
    b.label = pl.label;
    const Eigen::Vector3d nc = T_cd.linear() * pl.normal;  // the plane in the colour frame
    const double dc = pl.d - nc.dot(T_cd.translation());
    bool ok = true;
    for (const cv::Point& p : poly) {
      Eigen::Vector3d X;
      if (!lift(Kd, p.x, p.y, pl.normal, pl.d, X)) {
        ok = false;
        break;
      }
      b.depth_px.emplace_back(p.x, p.y);
      b.raw_points.push_back(X);
      b.raw_color_px.push_back(Kc.project(T_cd * X));
    }
    if (!ok) continue;
    const int nv = static_cast<int>(b.raw_color_px.size());
    // Edge lines, refined by the matched colour segments.
    std::vector<Line> lines(nv);
    b.edge_matched.assign(nv, false);
    for (int i = 0; i < nv; ++i) {
      const Eigen::Vector2d A = b.raw_color_px[i], B = b.raw_color_px[(i + 1) % nv];
      const Eigen::Vector2d dir = (B - A).normalized();
      const double len = (B - A).norm();
      lines[i].n = Eigen::Vector2d(-dir.y(), dir.x());
      lines[i].c = lines[i].n.dot(A);
      if (len < o.min_edge_px) continue;
      ++res.edges;
      // Candidate segments: parallel, close, overlapping the edge.
      struct Cand {
        Eigen::Vector2d P, Q;
        double len, offset, overlap;
      };
      std::vector<Cand> cands;
      for (const cv::Vec4f& s : segments) {
        const Eigen::Vector2d P(s[0], s[1]), Q(s[2], s[3]);
        const double sl = (Q - P).norm();
        if (sl < o.min_segment_px) continue;
        if (std::abs((Q - P).dot(dir)) / sl < cos_max) continue;
        const double op = lines[i].n.dot(P) - lines[i].c, oq = lines[i].n.dot(Q) - lines[i].c;
        if (std::abs(op) > o.max_dist_px || std::abs(oq) > o.max_dist_px) continue;
        const double tp = (P - A).dot(dir), tq = (Q - A).dot(dir);
        const double overlap = std::min(std::max(tp, tq), len) - std::max(std::min(tp, tq), 0.0);
        if (overlap <= 0) continue;
        cands.push_back({P, Q, sl, 0.5 * (op + oq), overlap});
      }
      if (cands.empty()) continue;
      // The boundary is the one line the most overlap supports; parallel texture edges
      // nearby (other offsets) are left out.
      std::size_t best = 0;
      for (std::size_t k = 1; k < cands.size(); ++k)
        if (cands[k].overlap > cands[best].overlap) best = k;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
      double wsum = 0;
      for (const Cand& c : cands) {
        if (std::abs(c.offset - cands[best].offset) > o.line_tolerance_px) continue;
        for (const Eigen::Vector2d& x : {c.P, c.Q, Eigen::Vector2d(0.5 * (c.P + c.Q))}) {
          mean += c.len * x;
          S += c.len * x * x.transpose();
          wsum += c.len;
        }
      }
      if (wsum <= 0) continue;
      mean /= wsum;
      const Eigen::Matrix2d C = S / wsum - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
      Eigen::Vector2d n = es.eigenvectors().col(0);
      if (n.dot(lines[i].n) < 0) n = -n;
      lines[i] = {n, n.dot(mean)};
      b.edge_matched[i] = true;
      ++res.edges_matched;
    }
    // Vertices: intersections of consecutive edge lines (vertex i joins edges i-1 and i).
    for (int i = 0; i < nv; ++i) {
      const int prev = (i + nv - 1) % nv;
      Eigen::Vector2d x = b.raw_color_px[i];
      const bool touched = b.edge_matched[prev] || b.edge_matched[i];
      if (touched &&
          std::abs(lines[prev].n.x() * lines[i].n.y() - lines[prev].n.y() * lines[i].n.x()) > sin_corner) {
        Eigen::Vector2d y;
        if (intersect(lines[prev], lines[i], y) && (y - x).norm() < 4 * o.max_dist_px) x = y;
      } else if (b.edge_matched[i]) {
        x -= (lines[i].n.dot(x) - lines[i].c) * lines[i].n;  // onto the refined line
      } else if (b.edge_matched[prev]) {
        x -= (lines[prev].n.dot(x) - lines[prev].c) * lines[prev].n;
      }
      b.color_px.push_back(x);
      Eigen::Vector3d Xc;
      if (lift(Kc, x.x(), x.y(), nc, dc, Xc))
        b.points.push_back(T_cd.inverse() * Xc);
      else
        b.points.push_back(b.raw_points[i]);
    }
    res.boundaries.push_back(std::move(b));
  }
  return res;
}

PlaneBoundaries frame_boundaries(const RgbdFrame& frame, const Planes& planes,
                                 const BoundaryOptions& options) {
  std::vector<PlaneInput> in;
  for (const auto& p : planes.planes) in.push_back({p.label, p.normal, p.d});
  const BoundaryResult r =
      refine_boundaries(planes.labels, in, frame.depth_camera, detect_segments(frame.color),
                        frame.color_camera, frame.T_color_depth, options);
  PlaneBoundaries out;
  out.index = frame.index;
  for (const auto& b : r.boundaries)
    out.boundaries.push_back({b.label, b.depth_px, b.color_px, b.points, b.edge_matched});
  return out;
}

}  // namespace rgbdflow::boundary
