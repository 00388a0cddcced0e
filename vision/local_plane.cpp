#include "vision/local_plane.hpp"

#include <algorithm>
#include <limits>
#include <numbers>
#include <vector>

#include "vision/finite_point.hpp"

namespace procam::vision {
namespace {

double rayAngle(const cv::Vec3f& a, const cv::Vec3f& b) {
  const double c = a.dot(b) / (cv::norm(a) * cv::norm(b));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

double estimatePixelPitch(const cv::Mat& points) {
  if (points.empty() || points.type() != CV_32FC3) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> angles;
  // A sparse sample is plenty for a median and keeps this cheap on full maps.
  const int step = std::max(1, std::min(points.rows, points.cols) / 64);
  for (int y = 0; y + 1 < points.rows; y += step) {
    const auto* r0 = points.ptr<cv::Vec3f>(y);
    const auto* r1 = points.ptr<cv::Vec3f>(y + 1);
    for (int x = 0; x + 1 < points.cols; x += step) {
      if (!isFinitePoint(r0[x])) continue;
      if (isFinitePoint(r0[x + 1])) angles.push_back(rayAngle(r0[x], r0[x + 1]));
      if (isFinitePoint(r1[x])) angles.push_back(rayAngle(r0[x], r1[x]));
    }
  }
  angles.erase(std::remove_if(angles.begin(), angles.end(), [](double a) { return !(a > 0); }),
               angles.end());
  if (angles.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto mid = angles.begin() + std::ptrdiff_t(angles.size() / 2);
  std::nth_element(angles.begin(), mid, angles.end());
  return *mid;
}

void symmetricEigen3(const cv::Matx33d& C, cv::Vec3d& ev, cv::Vec3d& v0) {
  const double p1 = C(0, 1) * C(0, 1) + C(0, 2) * C(0, 2) + C(1, 2) * C(1, 2);
  const double q = (C(0, 0) + C(1, 1) + C(2, 2)) / 3.0;
  if (p1 <= 1e-30 * std::max(1.0, q * q)) {
    // Diagonal: the smallest diagonal entry's axis.
    ev = {C(0, 0), C(1, 1), C(2, 2)};
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (ev[i] < ev[k]) k = i;
    v0 = {0, 0, 0};
    v0[k] = 1;
    std::sort(ev.val, ev.val + 3);
    return;
  }
  const double p2 = (C(0, 0) - q) * (C(0, 0) - q) + (C(1, 1) - q) * (C(1, 1) - q) +
                    (C(2, 2) - q) * (C(2, 2) - q) + 2 * p1;
  const double p = std::sqrt(p2 / 6.0);
  const cv::Matx33d B = (1.0 / p) * (C - q * cv::Matx33d::eye());
  const double r = std::clamp(cv::determinant(B) / 2.0, -1.0, 1.0);
  const double phi = std::acos(r) / 3.0;
  const double l2 = q + 2 * p * std::cos(phi);                             // largest
  const double l0 = q + 2 * p * std::cos(phi + 2 * std::numbers::pi / 3);  // smallest
  const double l1 = 3 * q - l0 - l2;
  ev = {l0, l1, l2};
  // The null vector of C - l0 I is the largest cross product of two of its rows.
  const cv::Matx33d M = C - l0 * cv::Matx33d::eye();
  const cv::Vec3d r0(M(0, 0), M(0, 1), M(0, 2)), r1(M(1, 0), M(1, 1), M(1, 2)),
      r2(M(2, 0), M(2, 1), M(2, 2));
  const cv::Vec3d c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const double n01 = c01.dot(c01), n02 = c02.dot(c02), n12 = c12.dot(c12);
  cv::Vec3d best = c01;
  double nb = n01;
  if (n02 > nb) best = c02, nb = n02;
  if (n12 > nb) best = c12, nb = n12;
  if (nb <= 0) {
    v0 = {0, 0, 1};
    return;
  }
  v0 = best * (1.0 / std::sqrt(nb));
}

LocalPlanes fitLocalPlanes(const cv::Mat& points, const LocalPlaneOptions& o) {
  LocalPlanes out;
  if (points.empty() || points.type() != CV_32FC3) return out;
  out.pitch_rad = estimatePixelPitch(points);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.normals.create(points.size(), CV_32FC3);
  out.normals.setTo(cv::Scalar::all(nan));
  out.curvature.create(points.size(), CV_32F);
  out.curvature.setTo(cv::Scalar::all(nan));
  if (!(out.pitch_rad > 0)) return out;
  const int r = std::max(1, o.radius_px);
  for (int y = 0; y < points.rows; ++y) {
    const auto* prow = points.ptr<cv::Vec3f>(y);
    auto* nrow = out.normals.ptr<cv::Vec3f>(y);
    auto* crow = out.curvature.ptr<float>(y);
    for (int x = 0; x < points.cols; ++x) {
      const cv::Vec3f& c = prow[x];
      if (!isFinitePoint(c)) continue;
      // Neighbours on the centre's surface: the window may reach r pixels away, so the allowed
      // gap grows with the pixel distance.
      const double lim = o.discontinuity_factor * out.pitch_rad * cv::norm(c);
      double n = 0;
      cv::Vec3d s(0, 0, 0);
      cv::Matx33d ss = cv::Matx33d::zeros();
      for (int v = std::max(0, y - r); v <= std::min(points.rows - 1, y + r); ++v) {
        const auto* q = points.ptr<cv::Vec3f>(v);
        for (int u = std::max(0, x - r); u <= std::min(points.cols - 1, x + r); ++u) {
          const cv::Vec3f& p = q[u];
          if (!isFinitePoint(p)) continue;
          const cv::Vec3f d = p - c;
          const double steps = std::max(std::abs(u - x), std::abs(v - y));
          if (d.dot(d) > lim * lim * steps * steps) continue;
          // Centred on c for numerical range: absolute coordinates are metres in mm.
          const cv::Vec3d dd(d);
          s += dd;
          ss += dd * dd.t();
          n += 1;
        }
      }
      if (n < o.min_neighbours) continue;
      const cv::Vec3d m = s * (1.0 / n);
      const cv::Matx33d C = ss * (1.0 / n) - m * m.t();
      cv::Vec3d ev, nv;
      symmetricEigen3(C, ev, nv);
      if (cv::Vec3d(c).dot(nv) > 0) nv = -nv;
      const double trace = ev[0] + ev[1] + ev[2];
      nrow[x] = cv::Vec3f(nv);
      crow[x] = trace > 0 ? float(std::max(0.0, ev[0]) / trace) : 0.f;
    }
  }
  return out;
}

}  // namespace procam::vision
