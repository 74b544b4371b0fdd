// Five-point RANSAC + recoverPose + degeneracy checks + prior rejection.
#include "rgbdflow/sfm/five_point.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace rgbdflow::colour {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

int cv_method(RobustMethod m) {
  switch (m) {
    case RobustMethod::kUsacAccurate:
      return cv::USAC_ACCURATE;
    case RobustMethod::kUsacMagsac:
      return cv::USAC_MAGSAC;
    case RobustMethod::kRansac:
      return cv::RANSAC;
  }
  return cv::USAC_ACCURATE;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

double sampson_px(const Eigen::Matrix3d& E, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                  double focal_px) {
  const Eigen::Vector3d Ex1 = E * x1;
  const Eigen::Vector3d Etx2 = E.transpose() * x2;
  const double num = x2.dot(Ex1);
  const double den = Ex1.x() * Ex1.x() + Ex1.y() * Ex1.y() + Etx2.x() * Etx2.x() + Etx2.y() * Etx2.y();
  return den > 0 ? std::abs(num) / std::sqrt(den) * focal_px : 0.0;
}

FivePointResult estimate_five_point(const std::vector<cv::Point2d>& ref_px,
                                    const std::vector<cv::Point2d>& cur_px, const Eigen::Matrix3d& K,
                                    const FivePointOptions& o) {
  if (ref_px.size() != cur_px.size()) throw std::invalid_argument("estimate_five_point: size mismatch");
  FivePointResult r;
  const int n = static_cast<int>(ref_px.size());
  r.inlier_mask.assign(ref_px.size(), 0);
  if (n < 5) {
    r.status = "fewer than 5 matches (" + std::to_string(n) + ")";
    return r;
  }
  cv::Mat Kcv;
  cv::eigen2cv(K, Kcv);
  const auto t0 = Clock::now();
  cv::Mat mask;
  cv::Mat E = cv::findEssentialMat(ref_px, cur_px, Kcv, cv_method(o.method), o.confidence, o.threshold_px,
                                   o.max_iterations, mask);
  if (E.empty() || E.rows < 3 || E.cols != 3) {
    r.status = "no essential matrix found";
    r.ransac_ms = ms_since(t0);
    return r;
  }
  if (E.rows > 3) E = E.rowRange(0, 3).clone();  // several solutions: the first is the best-supported
  cv::Mat Rcv, tcv;
  // A large distanceThresh: with short baselines almost every point is far in baselines,
  // and the default (50) discards them and can return a rotation flipped by 180 deg.
  const int good = cv::recoverPose(E, ref_px, cur_px, Kcv, Rcv, tcv, o.distance_thresh, mask);
  r.ransac_ms = ms_since(t0);
  if (good < o.min_inliers) {
    r.status = "too few inliers (" + std::to_string(good) + " < " + std::to_string(o.min_inliers) + ")";
    return r;
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(Rcv, R);
  cv::cv2eigen(tcv, t);
  t.normalize();

  const Eigen::Matrix3d Kinv = K.inverse();
  const double focal = 0.5 * (K(0, 0) + K(1, 1));
  std::vector<Eigen::Vector3d> all1(n), all2(n);
  for (int i = 0; i < n; ++i) {
    all1[i] = Kinv * Eigen::Vector3d(ref_px[i].x, ref_px[i].y, 1.0);
    all2[i] = Kinv * Eigen::Vector3d(cur_px[i].x, cur_px[i].y, 1.0);
  }
  std::vector<Eigen::Vector3d> x1, x2;
  std::vector<int> idx;
  const auto select = [&](const auto& is_inlier) {
    x1.clear();
    x2.clear();
    idx.clear();
    for (int i = 0; i < n; ++i) {
      if (!is_inlier(i)) continue;
      x1.push_back(all1[i]);
      x2.push_back(all2[i]);
      idx.push_back(i);
    }
  };
  select([&](int i) { return mask.at<std::uint8_t>(i) != 0; });

  if (o.refine) {
    const auto t1 = Clock::now();
    const int rounds = std::max(1, o.refine_rounds);
    for (int round = 0; round < rounds; ++round) {
      // Robust noise scale of the current inliers (MAD of the Sampson errors): the Huber
      // scale and the re-selection threshold follow the data, so a precise matcher is
      // not dragged by near-threshold mismatches and a noisy one does not lose inliers.
      const Eigen::Matrix3d E0 = skew(t) * R;
      std::vector<double> abs_err;
      abs_err.reserve(x1.size());
      for (std::size_t k = 0; k < x1.size(); ++k) abs_err.push_back(sampson_px(E0, x1[k], x2[k], focal));
      const double sigma = std::max(0.02, 1.4826 * median(abs_err));
      const double huber = std::clamp(2.0 * sigma, 0.05, o.refine_huber_px);
      const Eigen::Matrix3d R_before = R;
      const Eigen::Vector3d t_before = t;
      const RefineResult lm = refine_relative_pose(x1, x2, R, t, focal, huber, o.refine_iterations);
      r.refine_iterations += lm.iterations;
      // Keep the refinement only if it lowered the robust cost.
      if (!(lm.final_cost <= lm.initial_cost && lm.R.allFinite() && lm.t.allFinite())) break;
      R = lm.R;
      t = lm.t.normalized();
      r.refined = true;
      if (round + 1 == rounds) break;
      // Re-select inliers under the refined model: Sampson error within 3 sigma (bounded
      // by refine_inlier_px) and cheirality (in front of both cameras).
      const double gate = std::clamp(3.0 * sigma, 0.5 * o.threshold_px, o.refine_inlier_px);
      const Eigen::Matrix3d Ecur = skew(t) * R;
      const std::size_t before = idx.size();
      const auto keep_x1 = x1, keep_x2 = x2;
      const auto keep_idx = idx;
      select([&](int i) {
        if (sampson_px(Ecur, all1[i], all2[i], focal) > gate) return false;
        const Eigen::Vector3d a = R * all1[i];
        // Depths (z1, z2) solving z2 x2 = z1 R x1 + t in least squares.
        Eigen::Matrix<double, 3, 2> A;
        A << a, -all2[i];
        const Eigen::Vector2d z = A.colPivHouseholderQr().solve(-t);
        return z.x() > 0 && z.y() > 0;
      });
      if (static_cast<int>(idx.size()) < std::max<int>(o.min_inliers, static_cast<int>(before / 2))) {
        // The refined model explains far fewer matches (e.g. t drifted where cheirality
        // fails): keep the previous model and its inlier set.
        R = R_before;
        t = t_before;
        x1 = keep_x1;
        x2 = keep_x2;
        idx = keep_idx;
        break;
      }
      if (idx.size() == before && round > 0) break;
    }
    r.refine_ms = ms_since(t1);
  }

  // Residual and rotation-compensated parallax over the inliers.
  const Eigen::Matrix3d Emat = skew(t) * R;
  double ss = 0;
  std::vector<double> parallax;
  parallax.reserve(x1.size());
  for (std::size_t k = 0; k < x1.size(); ++k) {
    const double e = sampson_px(Emat, x1[k], x2[k], focal);
    ss += e * e;
    const Eigen::Vector3d p = K * (R * x1[k]);
    const Eigen::Vector2d rotated = p.head<2>() / p.z();
    const int i = idx[k];
    parallax.push_back((rotated - Eigen::Vector2d(cur_px[i].x, cur_px[i].y)).norm());
    r.inlier_mask[i] = 1;
  }
  r.inliers = static_cast<int>(x1.size());
  r.residual_px = std::sqrt(ss / std::max<std::size_t>(1, x1.size()));
  r.median_parallax_px = median(parallax);
  r.R_cur_ref = R;
  r.t_cur_ref = t;
  r.T_ref_cur.linear() = R.transpose();
  r.T_ref_cur.translation() = -R.transpose() * t;
  if (r.inliers < o.min_inliers) {
    r.status = "too few inliers after refinement (" + std::to_string(r.inliers) + ")";
    return r;
  }
  if (r.median_parallax_px < o.min_parallax_px) {
    char buf[160];
    std::snprintf(
        buf, sizeof buf,
        "degenerate: median parallax %.2f px < %.2f px after rotation (pure rotation or no baseline)",
        r.median_parallax_px, o.min_parallax_px);
    r.status = buf;
    return r;
  }
  r.valid = true;
  return r;
}

PriorRejection reject_by_prior(const std::vector<std::optional<Eigen::Vector3d>>& X_ref,
                               const std::vector<cv::Point2d>& cur_px, const Eigen::Isometry3d& T_cur_ref,
                               const Eigen::Matrix3d& K, double threshold_px) {
  if (X_ref.size() != cur_px.size()) throw std::invalid_argument("reject_by_prior: size mismatch");
  PriorRejection r;
  r.keep.assign(cur_px.size(), 1);
  for (std::size_t i = 0; i < X_ref.size(); ++i) {
    if (!X_ref[i]) continue;
    ++r.checked;
    const Eigen::Vector3d Y = T_cur_ref * *X_ref[i];
    bool ok = Y.z() > 0;
    if (ok) {
      const Eigen::Vector3d p = K * Y;
      ok = (p.head<2>() / p.z() - Eigen::Vector2d(cur_px[i].x, cur_px[i].y)).norm() <= threshold_px;
    }
    if (!ok) {
      r.keep[i] = 0;
      ++r.rejected;
    }
  }
  return r;
}

}  // namespace rgbdflow::colour
