#include "vision/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include "vision/calib_format.hpp"

#include <opencv2/calib3d.hpp>

namespace procam::vision {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite(const cv::Matx33d& m) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(m.val[i])) return false;
  return true;
}

// Distortion and its 2x2 Jacobian at p (normalised coordinates), for Newton's method.
struct Distorted {
  cv::Point2d p;
  double j00, j01, j10, j11;
};

Distorted distortWithJacobian(const cv::Vec<double, kMaxDistortion>& d, cv::Point2d p) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4], k4 = d[5], k5 = d[6],
               k6 = d[7];
  const double x = p.x, y = p.y;
  const double r2 = x * x + y * y;
  const double num = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double den = 1 + r2 * (k4 + r2 * (k5 + r2 * k6));
  const double kr = num / den;
  const double dnum = k1 + r2 * (2 * k2 + 3 * k3 * r2);
  const double dden = k4 + r2 * (2 * k5 + 3 * k6 * r2);
  const double dkr = (dnum * den - num * dden) / (den * den);  // d kr / d r2
  Distorted out;
  out.p.x = x * kr + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  out.p.y = y * kr + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  out.j00 = kr + 2 * x * x * dkr + 2 * p1 * y + 6 * p2 * x;
  out.j01 = 2 * x * y * dkr + 2 * p1 * x + 2 * p2 * y;
  out.j10 = 2 * x * y * dkr + 2 * p1 * x + 2 * p2 * y;
  out.j11 = kr + 2 * y * y * dkr + 6 * p1 * y + 2 * p2 * x;
  return out;
}

}  // namespace

bool CameraModel::hasDistortion() const {
  for (int i = 0; i < kMaxDistortion; ++i)
    if (dist[i] != 0.0) return true;
  return false;
}

cv::Point2d CameraModel::distortNormalized(cv::Point2d p) const {
  return distortWithJacobian(dist, p).p;
}

cv::Point2d CameraModel::undistortNormalized(cv::Point2d target) const {
  if (!hasDistortion()) return target;
  cv::Point2d x = target;
  for (int it = 0; it < 30; ++it) {
    const Distorted d = distortWithJacobian(dist, x);
    const double ex = d.p.x - target.x, ey = d.p.y - target.y;
    const double det = d.j00 * d.j11 - d.j01 * d.j10;
    if (!std::isfinite(det) || std::abs(det) < 1e-12) return {kNaN, kNaN};
    const double sx = (d.j11 * ex - d.j01 * ey) / det;
    const double sy = (d.j00 * ey - d.j10 * ex) / det;
    x.x -= sx;
    x.y -= sy;
    if (std::abs(sx) + std::abs(sy) < 1e-15) break;
  }
  // A lens model can fold over far outside its calibrated field; refuse points that do not map
  // back.
  const cv::Point2d back = distortNormalized(x);
  if (std::abs(back.x - target.x) + std::abs(back.y - target.y) > 1e-9) return {kNaN, kNaN};
  return x;
}

cv::Point2d CameraModel::pixelToNormalized(cv::Point2d px) const {
  const cv::Point2d d((px.x - cx()) / fx(), (px.y - cy()) / fy());
  return undistortNormalized(d);
}

cv::Point2d CameraModel::normalizedToPixel(cv::Point2d n) const {
  const cv::Point2d d = distortNormalized(n);
  return {fx() * d.x + cx(), fy() * d.y + cy()};
}

cv::Point2d CameraModel::project(const cv::Vec3d& X) const {
  if (!(X[2] > 0)) return {kNaN, kNaN};
  return normalizedToPixel({X[0] / X[2], X[1] / X[2]});
}

cv::Vec3d CameraModel::ray(cv::Point2d pixel) const {
  const cv::Point2d n = pixelToNormalized(pixel);
  return {n.x, n.y, 1.0};
}

cv::Mat CameraModel::distortionMat() const {
  cv::Mat d(1, dist_count, CV_64F);
  for (int i = 0; i < dist_count; ++i) d.at<double>(0, i) = dist[i];
  return d;
}

std::expected<void, std::string> CameraModel::setDistortion(const cv::Mat& d) {
  const int n = static_cast<int>(d.total());
  if (!d.empty() && d.channels() != 1)
    return std::unexpected(detail::format("distortion has {} channels, expected 1", d.channels()));
  if (n != 0 && n != 4 && n != 5 && n != 8)
    return std::unexpected(
        detail::format("distortion has {} coefficients, expected 4, 5 or 8 (k1 k2 p1 p2 [k3 [k4 k5 "
                       "k6]])",
                       n));
  cv::Mat flat;
  d.reshape(1, 1).convertTo(flat, CV_64F);
  dist = {};
  for (int i = 0; i < n; ++i) dist[i] = flat.at<double>(0, i);
  dist_count = n == 0 ? 5 : n;
  return {};
}

std::expected<void, std::string> CameraModel::validate(std::string_view what) const {
  if (!finite(K)) return std::unexpected(detail::format("{}: camera matrix has NaN or Inf", what));
  if (!(fx() > 0) || !(fy() > 0))
    return std::unexpected(detail::format(
        "{}: camera matrix is singular or flipped (fx {}, fy {}), expected positive focal lengths",
        what, fx(), fy()));
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    return std::unexpected(detail::format(
        "{}: camera matrix rows 2-3 must be (0 fy cy) and (0 0 1), got ({} {} {}) ({} {} {})", what,
        K(1, 0), K(1, 1), K(1, 2), K(2, 0), K(2, 1), K(2, 2)));
  for (int i = 0; i < kMaxDistortion; ++i)
    if (!std::isfinite(dist[i]))
      return std::unexpected(
          detail::format("{}: distortion coefficient {} is {}", what, i, dist[i]));
  if (size.width < 0 || size.height < 0)
    return std::unexpected(
        detail::format("{}: image size {}x{} is negative", what, size.width, size.height));
  return {};
}

Pose Pose::inverse() const {
  Pose p;
  p.R = R.t();
  p.T = -(p.R * T);
  return p;
}

Pose Pose::then(const Pose& next) const {
  Pose p;
  p.R = next.R * R;
  p.T = next.R * T + next.T;
  return p;
}

Pose Pose::fromRodrigues(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  Pose p;
  cv::Rodrigues(rvec, p.R);
  p.T = tvec;
  return p;
}

cv::Vec3d Pose::rodrigues() const {
  cv::Vec3d r;
  cv::Rodrigues(R, r);
  return r;
}

std::expected<void, std::string> Pose::validate(std::string_view what) const {
  if (!finite(R)) return std::unexpected(detail::format("{}: R has NaN or Inf", what));
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(T[i])) return std::unexpected(detail::format("{}: T has NaN or Inf", what));
  const double err = cv::norm(R.t() * R - cv::Matx33d::eye(), cv::NORM_INF);
  const double det = cv::determinant(R);
  if (err > 1e-6 || std::abs(det - 1) > 1e-6)
    return std::unexpected(detail::format(
        "{}: R is not a rotation (|R^T R - I| = {:.3g}, det = {:.6g}), expected orthonormal with "
        "det +1",
        what, err, det));
  return {};
}

double rotationDifferenceDeg(const cv::Matx33d& a, const cv::Matx33d& b) {
  // The rotation vector's length, not acos of the trace: acos loses all precision near zero.
  cv::Vec3d r;
  cv::Rodrigues(a.t() * b, r);
  return cv::norm(r) * 180.0 / CV_PI;
}

std::expected<void, std::string> ProCamRig::validate() const {
  if (auto r = camera.validate("camera"); !r) return r;
  if (auto r = projector.validate("projector"); !r) return r;
  if (auto r = cam_to_proj.validate("camera-to-projector pose"); !r) return r;
  return {};
}

}  // namespace procam::vision
