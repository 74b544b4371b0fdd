// Checkerboard calibration with OpenCV calib3d (see calibrate.hpp).
#include "rgbdflow/calib/calibrate.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rgbdflow::calib {
namespace fs = std::filesystem;
namespace {

std::vector<cv::Point3f> board_points(const BoardOptions& b) {
  std::vector<cv::Point3f> pts;
  for (int j = 0; j < b.rows; ++j)
    for (int i = 0; i < b.cols; ++i)
      pts.emplace_back(static_cast<float>(i * b.square_m), static_cast<float>(j * b.square_m), 0.0f);
  return pts;
}

PinholeCamera to_camera(const cv::Mat& K, cv::Size size) {
  return {size.width,         size.height,        K.at<double>(0, 0),
          K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2)};
}

cv::Mat to_K(const PinholeCamera& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

}  // namespace

cv::Mat to_gray8(const cv::Mat& image) {
  cv::Mat g = image;
  if (g.channels() == 3)
    cv::cvtColor(g, g, cv::COLOR_BGR2GRAY);
  else if (g.channels() == 4)
    cv::cvtColor(g, g, cv::COLOR_BGRA2GRAY);
  if (g.depth() != CV_8U) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(g, &lo, &hi);
    g.convertTo(g, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  }
  return g;
}

Detection detect_board(const cv::Mat& image, const std::string& name, const CalibOptions& o) {
  Detection d;
  d.name = name;
  const cv::Mat gray = to_gray8(image);
  const cv::Size pattern(o.board.cols, o.board.rows);
  d.found = cv::findChessboardCorners(
      gray, pattern, d.corners,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (!d.found) {
    d.corners.clear();
    return d;
  }
  const int w = o.subpix_half_window_px;
  cv::cornerSubPix(gray, d.corners, cv::Size(w, w), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  // The detector may start at either end of the board; two cameras of one rig must
  // agree, so the first corner is always the one nearer the image origin.
  if (d.corners.front().x + d.corners.front().y > d.corners.back().x + d.corners.back().y)
    std::reverse(d.corners.begin(), d.corners.end());
  return d;
}

CameraResult calibrate_camera(const std::vector<cv::Mat>& images, const std::vector<std::string>& names,
                              const CalibOptions& o) {
  CameraResult r;
  if (images.empty()) {
    r.error = "no images";
    return r;
  }
  r.image_size = images[0].size();
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  const auto grid = board_points(o.board);
  for (std::size_t k = 0; k < images.size(); ++k) {
    const std::string name = k < names.size() ? names[k] : std::to_string(k);
    if (images[k].size() != r.image_size) {
      r.error = name + ": image is " + std::to_string(images[k].cols) + "x" + std::to_string(images[k].rows) +
                ", the first is " + std::to_string(r.image_size.width) + "x" +
                std::to_string(r.image_size.height);
      return r;
    }
    r.detections.push_back(detect_board(images[k], name, o));
    if (r.detections.back().found) {
      obj.push_back(grid);
      img.push_back(r.detections.back().corners);
    }
  }
  if (static_cast<int>(img.size()) < o.min_views) {
    r.error = "board (" + std::to_string(o.board.cols) + "x" + std::to_string(o.board.rows) +
              " inner corners) found in " + std::to_string(img.size()) + " of " +
              std::to_string(images.size()) + " images; need at least " + std::to_string(o.min_views);
    return r;
  }
  int flags = 0;
  if (o.fix_k3) flags |= cv::CALIB_FIX_K3;
  if (o.zero_tangent) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat K, D, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  r.rms_px =
      cv::calibrateCamera(obj, img, r.image_size, K, D, rvecs, tvecs, std_intr, std_extr, per_view, flags,
                          cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-12));
  r.camera = to_camera(K, r.image_size);
  for (int k = 0; k < static_cast<int>(D.total()); ++k) r.distortion.push_back(D.at<double>(k));
  for (int k = 0; k < per_view.rows; ++k) r.per_view_rms_px.push_back(per_view.at<double>(k));
  r.ok = true;
  return r;
}

StereoResult calibrate_stereo(const CameraResult& color, const CameraResult& depth, const CalibOptions& o) {
  StereoResult r;
  if (!color.ok || !depth.ok) {
    r.error = "both cameras must be calibrated first";
    return r;
  }
  std::map<std::string, const Detection*> by_name;
  for (const auto& d : color.detections)
    if (d.found) by_name[d.name] = &d;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> pts_c, pts_d;
  const auto grid = board_points(o.board);
  for (const auto& d : depth.detections) {
    if (!d.found) continue;
    const auto it = by_name.find(d.name);
    if (it == by_name.end()) continue;
    obj.push_back(grid);
    pts_d.push_back(d.corners);
    pts_c.push_back(it->second->corners);
  }
  r.pairs = static_cast<int>(obj.size());
  if (r.pairs < 3) {
    r.error = "the board is found in both cameras in only " + std::to_string(r.pairs) +
              " image pair(s) with the same file name; need at least 3";
    return r;
  }
  cv::Mat Kd = to_K(depth.camera), Kc = to_K(color.camera), Dd(depth.distortion), Dc(color.distortion);
  cv::Mat R, T, E, F;
  r.rms_px = cv::stereoCalibrate(
      obj, pts_d, pts_c, Kd, Dd, Kc, Dc, depth.image_size, R, T, E, F, cv::CALIB_FIX_INTRINSIC,
      cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-12));
  // x_colour = R x_depth + T: the depth -> colour extrinsics.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.T_color_depth.matrix()(i, j) = R.at<double>(i, j);
    r.T_color_depth.matrix()(i, 3) = T.at<double>(i);
  }
  r.ok = true;
  return r;
}

ImageFolder load_image_folder(const std::string& dir) {
  ImageFolder f;
  if (!fs::is_directory(dir)) {
    f.ok = false;
    f.error = dir + ": not a directory";
    return f;
  }
  static const std::set<std::string> kExt{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file() && kExt.count(ext)) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
    if (m.empty()) {
      f.ok = false;
      f.error = p.string() + ": cannot read or decode the image";
      return f;
    }
    f.images.push_back(m);
    f.names.push_back(p.stem().string());
  }
  if (files.empty()) {
    f.ok = false;
    f.error = dir + ": no images (png, jpg, bmp, tif, pgm, ppm)";
  }
  return f;
}

cv::Mat render_checkerboard(const PinholeCamera& camera, const Eigen::Isometry3d& T_camera_board,
                            const BoardOptions& board, int supersample) {
  // Texture: (cols+1) x (rows+1) squares plus a white margin of one square.
  const int S = 64;  // texture pixels per square
  const int nx = board.cols + 3, ny = board.rows + 3;
  cv::Mat tex(ny * S, nx * S, CV_8UC1, cv::Scalar(235));
  for (int b = 1; b < ny - 1; ++b)
    for (int a = 1; a < nx - 1; ++a)
      if ((a + b) % 2 == 0) tex(cv::Rect(a * S, b * S, S, S)).setTo(25);
  // Texture pixel centre (u, v) -> board metres; the first inner corner (board
  // origin) is the pixel edge 2S, i.e. centre coordinate 2S - 0.5.
  const double m = board.square_m / S, o = -(2 * S - 0.5) * m;
  Eigen::Matrix3d A;
  A << m, 0, o, 0, m, o, 0, 0, 1;
  // Supersampled camera: area averaging of f x f blocks puts output pixel u at
  // supersampled coordinate f u + (f - 1) / 2.
  const double f = supersample, c = (f - 1) / 2;
  Eigen::Matrix3d Kss;
  Kss << f * camera.fx, 0, f * camera.cx + c, 0, f * camera.fy, f * camera.cy + c, 0, 0, 1;
  Eigen::Matrix3d Rt;
  Rt.col(0) = T_camera_board.rotation().col(0);
  Rt.col(1) = T_camera_board.rotation().col(1);
  Rt.col(2) = T_camera_board.translation();
  const Eigen::Matrix3d H = Kss * Rt * A;
  cv::Mat Hcv(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Hcv.at<double>(i, j) = H(i, j);
  cv::Mat big;
  cv::warpPerspective(tex, big, Hcv, cv::Size(camera.width * supersample, camera.height * supersample),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(110));
  cv::Mat out;
  cv::resize(big, out, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace rgbdflow::calib
