// Box dimensioning: platform plane, object segmentation, top-plane + footprint fit,
// colour edge refinement, and the production-line state machine. See box_measure.hpp.
#include "rgbdflow/box/box_measure.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::box {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// Viewing ray of pixel (u, v) at depth 1.
Eigen::Vector3d ray(const PinholeCamera& c, double u, double v) {
  return {(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0};
}

double sigma_z(const Options& o, double z) { return o.noise_c0_m + o.noise_c2 * z * z; }

/// Least-squares plane of points (PCA), oriented towards the camera (d > 0).
bool ls_plane(const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& idx, Eigen::Vector3d& n,
              double& d) {
  if (idx.size() < 3) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += pts[i];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d q = pts[i] - c;
    C += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  n = es.eigenvectors().col(0);
  d = -n.dot(c);
  if (d < 0) {
    n = -n;
    d = -d;
  }
  return true;
}

/// RANSAC + two least-squares refinements. `axis`/`max_tilt_rad`: when given, only
/// planes whose normal is within max_tilt of axis are accepted.
struct RansacOut {
  bool ok = false;
  Eigen::Vector3d n;
  double d = 0;
  std::vector<int> inliers;
  double rms = 0;
};
RansacOut ransac_plane(const std::vector<Eigen::Vector3d>& pts, double tol, int iterations,
                       const Eigen::Vector3d* axis = nullptr, double max_tilt_rad = 0) {
  RansacOut out;
  const int N = static_cast<int>(pts.size());
  if (N < 10) return out;
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> pick(0, N - 1);
  // Score on a subsample for speed; refine on all points.
  const int stride = std::max(1, N / 4000);
  int best = -1;
  Eigen::Vector3d best_n;
  double best_d = 0;
  const double cos_tilt = std::cos(max_tilt_rad);
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d& a = pts[pick(rng)];
    const Eigen::Vector3d& b = pts[pick(rng)];
    const Eigen::Vector3d& c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    if (axis && std::abs(n.dot(*axis)) < cos_tilt) continue;
    const double d = -n.dot(a);
    int count = 0;
    for (int i = 0; i < N; i += stride)
      if (std::abs(n.dot(pts[i]) + d) < tol) ++count;
    if (count > best) {
      best = count;
      best_n = n;
      best_d = d;
    }
  }
  if (best < 3) return out;
  Eigen::Vector3d n = best_n;
  double d = best_d;
  for (int r = 0; r < 3; ++r) {
    out.inliers.clear();
    for (int i = 0; i < N; ++i)
      if (std::abs(n.dot(pts[i]) + d) < tol) out.inliers.push_back(i);
    if (!ls_plane(pts, out.inliers, n, d)) return out;
  }
  out.inliers.clear();
  double ss = 0;
  for (int i = 0; i < N; ++i) {
    const double e = n.dot(pts[i]) + d;
    if (std::abs(e) < tol) {
      out.inliers.push_back(i);
      ss += e * e;
    }
  }
  out.ok = out.inliers.size() >= 3;
  out.n = n;
  out.d = d;
  out.rms = out.inliers.empty() ? 0 : std::sqrt(ss / static_cast<double>(out.inliers.size()));
  return out;
}

/// A 2-D line: points x with nrm . x = c (|nrm| = 1), fitted by total least squares.
struct Line2 {
  bool ok = false;
  Eigen::Vector2d nrm = Eigen::Vector2d::UnitX();
  double c = 0;
  double rms = 0;
  int n = 0;
};
Line2 fit_line(const std::vector<Eigen::Vector2d>& p, double reject_sigma = 2.5) {
  Line2 L;
  std::vector<Eigen::Vector2d> pts = p;
  for (int round = 0; round < 3; ++round) {
    if (pts.size() < 5) return Line2{};
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& q : pts) m += q;
    m /= static_cast<double>(pts.size());
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (const auto& q : pts) C += (q - m) * (q - m).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    L.nrm = es.eigenvectors().col(0);
    L.c = L.nrm.dot(m);
    double ss = 0;
    for (const auto& q : pts) ss += std::pow(L.nrm.dot(q) - L.c, 2);
    L.rms = std::sqrt(ss / static_cast<double>(pts.size()));
    L.n = static_cast<int>(pts.size());
    L.ok = true;
    if (round == 2) break;
    std::vector<Eigen::Vector2d> keep;
    const double lim = std::max(reject_sigma * L.rms, 1e-12);
    for (const auto& q : pts)
      if (std::abs(L.nrm.dot(q) - L.c) <= lim) keep.push_back(q);
    if (keep.size() == pts.size()) break;
    pts.swap(keep);
  }
  return L;
}

bool intersect(const Line2& a, const Line2& b, Eigen::Vector2d& x) {
  Eigen::Matrix2d A;
  A << a.nrm.transpose(), b.nrm.transpose();
  if (std::abs(A.determinant()) < 1e-9) return false;
  x = A.inverse() * Eigen::Vector2d(a.c, b.c);
  return true;
}

/// Plane-aligned 2-D frame: q = (e1 . p, e2 . p); a point on plane (n, d): p = E q - d n.
struct PlaneFrame {
  Eigen::Vector3d n, e1, e2;
  explicit PlaneFrame(const Eigen::Vector3d& normal) : n(normal) {
    e1 = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
    e2 = n.cross(e1);
  }
  [[nodiscard]] Eigen::Vector2d to2(const Eigen::Vector3d& p) const { return {e1.dot(p), e2.dot(p)}; }
  [[nodiscard]] Eigen::Vector3d to3(const Eigen::Vector2d& q, double d) const {
    return e1 * q.x() + e2 * q.y() - d * n;
  }
};

/// Ray (through the optical centre, in the camera frame) meets plane (n, d).
bool ray_plane(const Eigen::Vector3d& ray, const Eigen::Vector3d& n, double d, Eigen::Vector3d& p) {
  const double den = n.dot(ray);
  if (std::abs(den) < 1e-12) return false;
  const double t = -d / den;
  if (t <= 0) return false;
  p = t * ray;
  return true;
}

float bilinear(const cv::Mat& img, double u, double v) {
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  if (x < 0 || y < 0 || x + 1 >= img.cols || y + 1 >= img.rows) return -1.f;
  const float a = static_cast<float>(u - x), b = static_cast<float>(v - y);
  const float* r0 = img.ptr<float>(y);
  const float* r1 = img.ptr<float>(y + 1);
  return (1 - b) * ((1 - a) * r0[x] + a * r0[x + 1]) + b * ((1 - a) * r1[x] + a * r1[x + 1]);
}

/// The four side lines of a rectangle given by its corners (2-D, in order).
struct RectLines {
  Line2 side[4];
};

/// Corners from the four side lines; lengths of the two side pairs (mean of opposite sides).
bool rect_from_lines(const RectLines& r, Eigen::Vector2d corner[4], double& len01, double& len12) {
  for (int i = 0; i < 4; ++i)
    if (!r.side[i].ok) return false;
  // Corner i is where side i-1 meets side i (side i runs corner i -> corner i+1).
  for (int i = 0; i < 4; ++i)
    if (!intersect(r.side[(i + 3) % 4], r.side[i], corner[i])) return false;
  len01 = 0.5 * ((corner[1] - corner[0]).norm() + (corner[3] - corner[2]).norm());
  len12 = 0.5 * ((corner[2] - corner[1]).norm() + (corner[0] - corner[3]).norm());
  return true;
}

}  // namespace

const char* status_name(Status s) {
  // The states by enumerator; the events have the names of the payload's BoxStatus.
  static constexpr const char* kStates[] = {"learning", "empty", "waiting", "measured"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kStates) ? kStates[i] : box_status_name(box_status(s));
}

PlaneFit fit_platform(const cv::Mat& depth, const PinholeCamera& cam, const Options& o) {
  PlaneFit f;
  constexpr int kStride = 4;
  std::vector<Eigen::Vector3d> pts;
  std::int64_t grid = 0;
  double zsum = 0;
  for (int v = 0; v < depth.rows; v += kStride) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; u += kStride) {
      ++grid;
      const float z = row[u];
      if (z > 0 && std::isfinite(z)) {
        pts.push_back(ray(cam, u, v) * z);
        zsum += z;
      }
    }
  }
  if (pts.size() < 100) return f;
  const double tol = o.plane_tolerance_m + 3 * sigma_z(o, zsum / static_cast<double>(pts.size()));
  const RansacOut r = ransac_plane(pts, tol, 200);
  if (!r.ok) return f;
  f.n = r.n;
  f.d = r.d;
  f.rms_m = r.rms;
  f.inliers = static_cast<std::int64_t>(r.inliers.size());
  f.inlier_share = static_cast<double>(r.inliers.size()) / static_cast<double>(grid);
  f.ok = f.inlier_share >= o.min_platform_share;
  return f;
}

namespace {
cv::Mat height_above(const cv::Mat& depth, const PinholeCamera& cam, const PlaneFit& pl) {
  cv::Mat h(depth.size(), CV_32F, cv::Scalar(0));
  for (int v = 0; v < depth.rows; ++v) {
    const float* zr = depth.ptr<float>(v);
    float* hr = h.ptr<float>(v);
    const double ry = (v - cam.cy) / cam.fy;
    for (int u = 0; u < depth.cols; ++u) {
      const float z = zr[u];
      if (!(z > 0)) continue;
      const double rx = (u - cam.cx) / cam.fx;
      hr[u] = static_cast<float>(z * (pl.n.x() * rx + pl.n.y() * ry + pl.n.z()) + pl.d);
    }
  }
  return h;
}
}  // namespace

cv::Mat object_mask(const cv::Mat& depth, const PinholeCamera& cam, const PlaneFit& platform,
                    const Options& o, int* blobs) {
  const cv::Mat h = height_above(depth, cam, platform);
  cv::Mat m = h > o.height_threshold_m;
  cv::morphologyEx(m, m, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
  int kept = 0;
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= o.min_object_px) {
      keep[static_cast<std::size_t>(i)] = 255;
      ++kept;
    }
  cv::Mat out(m.size(), CV_8U);
  for (int v = 0; v < m.rows; ++v) {
    const int* lr = labels.ptr<int>(v);
    std::uint8_t* orow = out.ptr<std::uint8_t>(v);
    for (int u = 0; u < m.cols; ++u) orow[u] = keep[static_cast<std::size_t>(lr[u])];
  }
  if (blobs) *blobs = kept;
  return out;
}

Measurement measure_box(const cv::Mat& depth, const cv::Mat& color, const PinholeCamera& dc,
                        const PinholeCamera& cc, const Eigen::Isometry3d& T_color_depth,
                        const PlaneFit& platform, const Options& o) {
  Measurement m;
  int blobs = 0;
  const cv::Mat mask = object_mask(depth, dc, platform, o, &blobs);
  if (blobs == 0) {
    m.status = Status::kNotABox;
    m.detail = "nothing above the platform";
    return m;
  }
  if (blobs > 1) {
    m.status = Status::kMultipleObjects;
    m.detail = std::to_string(blobs) + " objects on the platform";
    return m;
  }
  const cv::Rect bb = cv::boundingRect(mask);
  const int g = o.border_margin_px;
  if (bb.x <= g || bb.y <= g || bb.x + bb.width >= depth.cols - g || bb.y + bb.height >= depth.rows - g) {
    m.status = Status::kTouchingBorder;
    m.detail = "object touches the depth image border";
    return m;
  }

  // Object points and their heights above the platform.
  std::vector<Eigen::Vector3d> pts;
  std::vector<cv::Point> px;
  std::vector<double> hts;
  for (int v = bb.y; v < bb.y + bb.height; ++v)
    for (int u = bb.x; u < bb.x + bb.width; ++u) {
      if (!mask.at<std::uint8_t>(v, u)) continue;
      const Eigen::Vector3d p = ray(dc, u, v) * depth.at<float>(v, u);
      pts.push_back(p);
      px.emplace_back(u, v);
      hts.push_back(platform.n.dot(p) + platform.d);
    }
  std::vector<double> hs = hts;
  const auto k99 = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(hs.size() - 1));
  std::nth_element(hs.begin(), hs.begin() + k99, hs.end());
  const double hmax = hs[static_cast<std::size_t>(k99)];
  const double z_top_guess = platform.d - hmax;  // roughly, for a camera looking down
  const double sz = sigma_z(o, std::max(0.05, z_top_guess));

  // Top plane: RANSAC on the upper points, parallel to the platform within top_tilt_deg.
  std::vector<Eigen::Vector3d> upper;
  std::vector<int> upper_idx;
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (hts[i] > 0.3 * hmax) {
      upper.push_back(pts[i]);
      upper_idx.push_back(static_cast<int>(i));
    }
  const double tol = std::max(0.001, 3 * sz);
  const RansacOut top = ransac_plane(upper, tol, 150, &platform.n, o.top_tilt_deg * kDegToRad);
  if (!top.ok || top.inliers.size() < 50) {
    m.status = Status::kNotABox;
    m.detail = "no planar top";
    return m;
  }
  const double tilt = std::acos(std::min(1.0, std::abs(top.n.dot(platform.n)))) / kDegToRad;
  m.top_rms_m = top.rms;
  if (tilt > o.top_tilt_deg || top.rms > std::max(0.001, o.max_top_rms_factor * sz)) {
    m.status = Status::kNotABox;
    m.detail = "top not planar / tilted (rms " + std::to_string(top.rms * 1e3) + " mm, tilt " +
               std::to_string(tilt) + " deg)";
    return m;
  }

  // Height: mean distance of the top points to the platform.
  double H = 0, z_top = 0;
  cv::Mat is_top(mask.size(), CV_8U, cv::Scalar(0));
  const PlaneFrame F(platform.n);
  std::vector<cv::Point2f> top2;
  for (int k : top.inliers) {
    const int i = upper_idx[static_cast<std::size_t>(k)];
    H += hts[static_cast<std::size_t>(i)];
    z_top += pts[static_cast<std::size_t>(i)].z();
    is_top.at<std::uint8_t>(px[static_cast<std::size_t>(i)]) = 255;
    const Eigen::Vector2d q = F.to2(pts[static_cast<std::size_t>(i)]);
    top2.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }
  const double n_top = static_cast<double>(top.inliers.size());
  H /= n_top;
  z_top /= n_top;
  const cv::RotatedRect rect_top = cv::minAreaRect(top2);
  // Fill: top points over the rectangle's area in depth pixels.
  const double dtop = platform.d - H;  // the top as a plane parallel to the platform
  cv::Point2f rc[4];
  rect_top.points(rc);
  std::vector<cv::Point2f> rc_img;
  Eigen::Vector2d corner2[4];
  for (int i = 0; i < 4; ++i) {
    corner2[i] = Eigen::Vector2d(rc[i].x, rc[i].y);
    const Eigen::Vector2d uv = dc.project(F.to3(corner2[i], dtop));
    rc_img.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  }
  const double area_px = cv::contourArea(rc_img);
  m.fill = area_px > 0 ? n_top / area_px : 0;
  // Object points outside the top rectangle (grown by a margin) on the platform: a box's
  // visible sides project onto its footprint edges; a lower part (L-shape) does not.
  {
    const Eigen::Vector2d c(rect_top.center.x, rect_top.center.y);
    const Eigen::Vector2d a0 = (corner2[1] - corner2[0]), a1 = (corner2[2] - corner2[1]);
    const double l0 = a0.norm(), l1 = a1.norm();
    const double margin = 3 * z_top / dc.fx + 0.002;
    std::size_t outside = 0;
    for (const auto& p : pts) {
      const Eigen::Vector2d q = F.to2(p) - c;
      if (std::abs(q.dot(a0) / l0) > 0.5 * l0 + margin || std::abs(q.dot(a1) / l1) > 0.5 * l1 + margin)
        ++outside;
    }
    m.outside_share = static_cast<double>(outside) / static_cast<double>(pts.size());
  }
  if (m.fill < o.min_fill || m.outside_share > o.max_outside_share) {
    m.status = Status::kNotABox;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "footprint not rectangular (top fill %.2f, object points outside the top %.0f %%)", m.fill,
                  100 * m.outside_share);
    m.detail = buf;
    return m;
  }

  // Depth-only edges: midpoints between a top pixel and a 4-neighbour that is not top,
  // lifted onto the top plane, fitted by one line per side of the rectangle.
  const double pitch = z_top / dc.fx;  // depth pixel footprint on the top [m]
  const double band = 3 * pitch + 0.001;
  std::vector<Eigen::Vector2d> side_pts[4];
  auto side_of = [&](const Eigen::Vector2d& q, double& dist) {
    int best = -1;
    dist = 1e9;
    for (int s = 0; s < 4; ++s) {
      const Eigen::Vector2d a = corner2[s], b = corner2[(s + 1) % 4];
      const Eigen::Vector2d ab = b - a;
      const double t = (q - a).dot(ab) / ab.squaredNorm();
      if (t < 0.08 || t > 0.92) continue;
      const double dd = std::abs((q - a).x() * ab.y() - (q - a).y() * ab.x()) / ab.norm();
      if (dd < dist) {
        dist = dd;
        best = s;
      }
    }
    return best;
  };
  const Eigen::Vector3d n_t = top.n;
  const double d_t = top.d;
  for (int k : top.inliers) {
    const cv::Point p0 = px[static_cast<std::size_t>(upper_idx[static_cast<std::size_t>(k)])];
    static const int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};
    for (int j = 0; j < 4; ++j) {
      const int u = p0.x + kDu[j], v = p0.y + kDv[j];
      if (u < 0 || v < 0 || u >= mask.cols || v >= mask.rows || is_top.at<std::uint8_t>(v, u)) continue;
      Eigen::Vector3d p;
      if (!ray_plane(ray(dc, p0.x + 0.5 * kDu[j], p0.y + 0.5 * kDv[j]), n_t, d_t, p)) continue;
      const Eigen::Vector2d q = F.to2(p);
      double dist = 0;
      const int s = side_of(q, dist);
      if (s >= 0 && dist < band) side_pts[s].push_back(q);
    }
  }
  RectLines depth_lines;
  for (int s = 0; s < 4; ++s) depth_lines.side[s] = fit_line(side_pts[s], 3.0);
  double a01 = 0, a12 = 0;
  Eigen::Vector2d dcorner[4];
  if (!rect_from_lines(depth_lines, dcorner, a01, a12)) {
    m.status = Status::kNotABox;
    m.detail = "footprint edges not found";
    return m;
  }
  // Uncertainties: line offset sigma per side, plus the relative scale error of the
  // top depth (depth noise of the plane fit and the platform) for the lateral sizes.
  auto line_sigma = [](const Line2& l) { return l.rms / std::sqrt(std::max(1, l.n)); };
  const double sig_H =
      std::sqrt(sz * sz / n_top + platform.rms_m * platform.rms_m / std::max<double>(1, platform.inliers)) +
      0.0001;
  // Depth edges also carry a systematic part per side (stereo edge fattening, mixed
  // pixels) that no residual shows: depth_edge_sys_px depth pixels.
  const double sys_depth = o.depth_edge_sys_px * pitch;
  auto dim_sigma = [&](const Line2& a, const Line2& b, double len, double sys) {
    const double sa = line_sigma(a), sb = line_sigma(b);
    const double scale = len * sig_H / z_top;
    return std::sqrt(sa * sa + sb * sb + 2 * sys * sys + scale * scale);
  };
  // Sides 0/2 run along 01, their offsets give the 12 size; sides 1/3 give the 01 size.
  const double s01 = dim_sigma(depth_lines.side[1], depth_lines.side[3], a01, sys_depth);
  const double s12 = dim_sigma(depth_lines.side[0], depth_lines.side[2], a12, sys_depth);
  const bool len_is_01 = a01 >= a12;
  m.depth_dims_m = {std::max(a01, a12), std::min(a01, a12), H};
  m.depth_sigma_m = {len_is_01 ? s01 : s12, len_is_01 ? s12 : s01, sig_H};
  m.dims_m = m.depth_dims_m;
  m.sigma_m = m.depth_sigma_m;

  // Box pose: centre of the top face, x along the length.
  Eigen::Vector2d c2 = Eigen::Vector2d::Zero();
  for (const auto& c : dcorner) c2 += 0.25 * c;
  const Eigen::Vector2d ax2 = len_is_01 ? (dcorner[1] - dcorner[0]) : (dcorner[2] - dcorner[1]);
  Eigen::Matrix3d R;
  const Eigen::Vector3d ex = (F.e1 * ax2.x() + F.e2 * ax2.y()).normalized();
  R.col(0) = ex;
  R.col(2) = platform.n;
  R.col(1) = platform.n.cross(ex);
  m.T_camera_box.linear() = R;
  m.T_camera_box.translation() = F.to3(c2, dtop);
  m.status = Status::kOk;

  // Colour refinement of the four top edges.
  if (!o.refine_colour || color.empty()) return m;
  cv::Mat gray;
  if (color.channels() == 3)
    cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
  else
    gray = color;
  gray.convertTo(gray, CV_32F);
  cv::GaussianBlur(gray, gray, {5, 5}, 1.0);
  const Eigen::Isometry3d T_depth_color = T_color_depth.inverse();
  // Top plane in the colour frame.
  const Eigen::Vector3d n_c = T_color_depth.linear() * n_t;
  const double d_c = d_t - n_c.dot(T_color_depth.translation());
  double z_c = 0;
  Eigen::Vector2d cimg[4];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = T_color_depth * F.to3(dcorner[i], d_t);  // on the fitted top plane approx.
    z_c += 0.25 * p.z();
    cimg[i] = cc.project(p);
    if (cimg[i].x() < 3 || cimg[i].y() < 3 || cimg[i].x() > cc.width - 4 || cimg[i].y() > cc.height - 4) {
      m.detail = "top outside the colour view: depth-only";
      return m;
    }
  }
  const double depth_px_in_colour = pitch * cc.fx / z_c;
  const double r = o.edge_search_px > 0 ? o.edge_search_px : std::max(3.0, 2.0 * depth_px_in_colour);
  Eigen::Vector2d img_centre = Eigen::Vector2d::Zero();
  for (const auto& c : cimg) img_centre += 0.25 * c;
  RectLines colour_lines;
  double rms_sum = 0;
  constexpr double kStep = 0.5;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d a = cimg[s], b = cimg[(s + 1) % 4];
    const Eigen::Vector2d t = (b - a).normalized();
    Eigen::Vector2d nout(t.y(), -t.x());
    if (nout.dot(0.5 * (a + b) - img_centre) < 0) nout = -nout;
    const double len = (b - a).norm();
    std::vector<Eigen::Vector2d> edge_img;
    const int nk = static_cast<int>(2 * r / kStep) + 1;
    std::vector<float> prof(static_cast<std::size_t>(nk));
    for (double sl = 0.08 * len; sl <= 0.92 * len; sl += 1.0) {
      const Eigen::Vector2d base = a + t * sl;
      bool inside = true;
      for (int k = 0; k < nk; ++k) {
        const Eigen::Vector2d q = base + nout * (-r + k * kStep);
        prof[static_cast<std::size_t>(k)] = bilinear(gray, q.x(), q.y());
        if (prof[static_cast<std::size_t>(k)] < 0) inside = false;
      }
      if (!inside) continue;
      // Gradient magnitude along the normal; the local maximum nearest the prediction.
      std::vector<float> gmag(static_cast<std::size_t>(nk), 0.f);
      float gmax = 0;
      for (int k = 1; k + 1 < nk; ++k) {
        gmag[static_cast<std::size_t>(k)] =
            std::abs(prof[static_cast<std::size_t>(k + 1)] - prof[static_cast<std::size_t>(k - 1)]);
        gmax = std::max(gmax, gmag[static_cast<std::size_t>(k)]);
      }
      if (gmax < 2.0f) continue;  // no edge (grey levels per step)
      int best = -1;
      double best_off = 1e9;
      for (int k = 2; k + 2 < nk; ++k) {
        const float gk = gmag[static_cast<std::size_t>(k)];
        if (gk < 0.5f * gmax || gk < gmag[static_cast<std::size_t>(k - 1)] ||
            gk < gmag[static_cast<std::size_t>(k + 1)])
          continue;
        const double off = std::abs(-r + k * kStep);
        if (off < best_off) {
          best_off = off;
          best = k;
        }
      }
      if (best < 0) continue;
      const double g0 = gmag[static_cast<std::size_t>(best - 1)], g1 = gmag[static_cast<std::size_t>(best)],
                   g2 = gmag[static_cast<std::size_t>(best + 1)];
      const double den = g0 - 2 * g1 + g2;
      const double sub = std::abs(den) > 1e-9 ? 0.5 * (g0 - g2) / den : 0.0;
      const double off = -r + (best + std::clamp(sub, -0.5, 0.5)) * kStep;
      edge_img.push_back(base + nout * off);
    }
    const Line2 li = fit_line(edge_img, 2.5);
    if (!li.ok || li.n < 10) {
      m.detail = "colour edge " + std::to_string(s) + " not found: depth-only";
      return m;
    }
    rms_sum += li.rms;
    // Lift the image line onto the top plane: two points far apart along it.
    const Eigen::Vector2d dir(-li.nrm.y(), li.nrm.x());
    const Eigen::Vector2d foot = li.nrm * li.c;
    const double t0 = (a - foot).dot(dir), t1 = (b - foot).dot(dir);
    Eigen::Vector3d P0, P1;
    const Eigen::Vector2d u0 = foot + dir * t0, u1 = foot + dir * t1;
    if (!ray_plane(ray(cc, u0.x(), u0.y()), n_c, d_c, P0) ||
        !ray_plane(ray(cc, u1.x(), u1.y()), n_c, d_c, P1)) {
      m.detail = "colour edge lift failed: depth-only";
      return m;
    }
    const Eigen::Vector2d q0 = F.to2(T_depth_color * P0), q1 = F.to2(T_depth_color * P1);
    Line2 l3;
    const Eigen::Vector2d dq = (q1 - q0).normalized();
    l3.nrm = Eigen::Vector2d(-dq.y(), dq.x());
    l3.c = l3.nrm.dot(q0);
    l3.ok = true;
    // Offset uncertainty in metres on the top: px residual / sqrt(n), plus 0.05 px floor.
    const double spx = li.rms / std::sqrt(static_cast<double>(li.n)) + 0.05;
    l3.rms = spx * z_c / cc.fx;
    l3.n = 1;
    colour_lines.side[s] = l3;
  }
  double c01 = 0, c12 = 0;
  Eigen::Vector2d ccorner[4];
  if (!rect_from_lines(colour_lines, ccorner, c01, c12)) {
    m.detail = "colour edges do not form a rectangle: depth-only";
    return m;
  }
  m.edge_rms_px = rms_sum / 4;
  const double cs01 = dim_sigma(colour_lines.side[1], colour_lines.side[3], c01, 0.0);
  const double cs12 = dim_sigma(colour_lines.side[0], colour_lines.side[2], c12, 0.0);
  const Eigen::Vector2d cdims(len_is_01 ? c01 : c12, len_is_01 ? c12 : c01);
  const Eigen::Vector2d csig(len_is_01 ? cs01 : cs12, len_is_01 ? cs12 : cs01);
  for (int i = 0; i < 2; ++i) {
    const double lim = o.max_colour_shift_sigma * std::hypot(m.depth_sigma_m[i], csig[i]) + 0.0005;
    if (std::abs(cdims[i] - m.depth_dims_m[i]) > lim) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "colour edges disagree with depth by %.2f mm: depth-only",
                    (cdims[i] - m.depth_dims_m[i]) * 1e3);
      m.detail = buf;
      return m;
    }
  }
  m.dims_m = {std::max(cdims.x(), cdims.y()), std::min(cdims.x(), cdims.y()), H};
  m.sigma_m = {cdims.x() >= cdims.y() ? csig.x() : csig.y(), cdims.x() >= cdims.y() ? csig.y() : csig.x(),
               sig_H};
  m.colour_refined = true;
  return m;
}

void BoxMeasurer::reset_object() {
  object_present_ = false;
  still_since_s_ = -1;
  prev_mask_.release();
  prev_depth_.release();
  avg_sum_.release();
  avg_count_.release();
  avg_frames_ = 0;
}

std::optional<Measurement> BoxMeasurer::step(const Frame& f) {
  const cv::Mat valid = f.depth > 0;
  if (state_ == Status::kLearning) {
    if (bg_sum_.empty()) {
      bg_sum_ = cv::Mat::zeros(f.depth.size(), CV_64F);
      bg_count_ = cv::Mat::zeros(f.depth.size(), CV_64F);
    }
    cv::accumulate(f.depth, bg_sum_, valid);
    cv::accumulate(cv::Mat::ones(f.depth.size(), CV_64F), bg_count_, valid);
    if (++bg_frames_ < o_.background_frames) return std::nullopt;
    cv::Mat avg;
    cv::divide(bg_sum_, cv::max(bg_count_, 1.0), avg);
    avg.convertTo(avg, CV_32F);
    platform_ = fit_platform(avg, f.depth_cam, o_);
    bg_sum_.release();
    bg_count_.release();
    bg_frames_ = 0;
    if (platform_.ok) {
      state_ = Status::kEmpty;
      return std::nullopt;
    }
    Measurement m;
    m.status = Status::kNoPlatform;
    char buf[120];
    std::snprintf(buf, sizeof buf, "platform plane covers %.0f %% of the image (need %.0f %%)",
                  100 * platform_.inlier_share, 100 * o_.min_platform_share);
    m.detail = buf;
    m.seq = f.seq;
    m.stamp_s = f.stamp_s;
    m.object_index = -1;
    return m;
  }

  int blobs = 0;
  const cv::Mat mask = object_mask(f.depth, f.depth_cam, platform_, o_, &blobs);
  if (blobs == 0) {
    std::optional<Measurement> out;
    if (object_present_ && state_ == Status::kWaiting) {
      Measurement m;
      m.status = Status::kNotStationary;
      m.detail = "object left before it was still for " + std::to_string(o_.still_time_s) + " s";
      m.object_index = objects_ - 1;
      m.seq = f.seq;
      m.stamp_s = f.stamp_s;
      out = m;
    }
    reset_object();
    state_ = Status::kEmpty;
    return out;
  }
  if (!object_present_) {
    object_present_ = true;
    ++objects_;
    state_ = Status::kWaiting;
  }
  if (state_ == Status::kMeasured) return std::nullopt;

  bool still = false;
  if (!prev_mask_.empty()) {
    cv::Mat diff;
    cv::bitwise_xor(mask, prev_mask_, diff);
    const double changed =
        cv::countNonZero(diff) / std::max(1.0, static_cast<double>(cv::countNonZero(mask)));
    cv::Mat both;
    cv::bitwise_and(mask, prev_mask_, both);
    cv::bitwise_and(both, valid, both);
    cv::bitwise_and(both, prev_depth_ > 0, both);
    std::vector<float> dz;
    for (int v = 0; v < both.rows; v += 2)
      for (int u = 0; u < both.cols; u += 2)
        if (both.at<std::uint8_t>(v, u))
          dz.push_back(std::abs(f.depth.at<float>(v, u) - prev_depth_.at<float>(v, u)));
    double med = 1e9;
    if (!dz.empty()) {
      std::nth_element(dz.begin(), dz.begin() + static_cast<std::ptrdiff_t>(dz.size() / 2), dz.end());
      med = dz[dz.size() / 2];
    }
    still = changed <= o_.still_mask_change && med <= o_.still_depth_m;
  }
  if (!still) {
    still_since_s_ = -1;
    avg_sum_ = cv::Mat::zeros(f.depth.size(), CV_64F);
    avg_count_ = cv::Mat::zeros(f.depth.size(), CV_64F);
    avg_frames_ = 0;
  } else if (still_since_s_ < 0) {
    still_since_s_ = prev_stamp_s_;
  }
  if (avg_frames_ < o_.max_average_frames) {
    cv::accumulate(f.depth, avg_sum_, valid);
    cv::accumulate(cv::Mat::ones(f.depth.size(), CV_64F), avg_count_, valid);
    ++avg_frames_;
  }
  prev_mask_ = mask;
  prev_depth_ = f.depth;
  prev_stamp_s_ = f.stamp_s;
  if (!still || f.stamp_s - still_since_s_ < o_.still_time_s - 1e-6) return std::nullopt;

  cv::Mat avg;
  cv::divide(avg_sum_, cv::max(avg_count_, 1.0), avg);
  avg.convertTo(avg, CV_32F);
  Measurement m = measure_box(avg, f.color, f.depth_cam, f.color_cam, f.T_color_depth, platform_, o_);
  m.object_index = objects_ - 1;
  m.seq = f.seq;
  m.stamp_s = f.stamp_s;
  m.frames_averaged = avg_frames_;
  state_ = Status::kMeasured;
  return m;
}

std::optional<Measurement> BoxMeasurer::step(const RgbdFrame& f, std::uint64_t seq) {
  return step(Frame{f.depth, f.color, f.depth_camera, f.color_camera, f.T_color_depth, seq, f.stamp_s});
}

BoxStatus box_status(Status s) {
  switch (s) {
    case Status::kNoPlatform:
      return BoxStatus::kNoPlatform;
    case Status::kTouchingBorder:
      return BoxStatus::kTouchingBorder;
    case Status::kMultipleObjects:
      return BoxStatus::kMultipleObjects;
    case Status::kNotABox:
      return BoxStatus::kNotABox;
    case Status::kNotStationary:
      return BoxStatus::kNotStationary;
    default:
      return BoxStatus::kOk;
  }
}

BoxMeasurement to_box_measurement(const Measurement& m) {
  BoxMeasurement out;
  out.status = box_status(m.status);
  out.status_name = box_status_name(out.status);
  out.detail = m.detail;
  out.object_index = m.object_index;
  out.seq = m.seq;
  out.stamp_s = m.stamp_s;
  out.frames_averaged = m.frames_averaged;
  if (out.valid()) {
    out.dims_mm = m.dims_m * 1e3;
    out.sigma_mm = m.sigma_m * 1e3;
    out.depth_only_dims_mm = m.depth_dims_m * 1e3;
    out.depth_only_sigma_mm = m.depth_sigma_m * 1e3;
    out.colour_refined = m.colour_refined;
    out.T_camera_box = m.T_camera_box;
    out.top_rms_mm = m.top_rms_m * 1e3;
  }
  return out;
}

}  // namespace rgbdflow::box
