#pragma once
// CameraModel's lens and the rigid poses written once over a scalar type, so that Ceres Solver
// differentiates the calibration residuals exactly (ceres::Jet) instead of by finite
// differences. With T = double they are the same formulas as CameraModel (camera_model.cpp);
// camera_model_autodiff_test holds the two together.
//
// Parameter blocks, as the refinements pack them:
//  - intrinsics: fx fy cx cy k1 k2 p1 p2 k3 (kIntrinsics); a rational model's k4..k6 are held
//    and passed separately (`rational`, may be null for none);
//  - pose: Rodrigues vector, then translation (kPoseParams): X_b = R X_a + T.
#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <array>
#include <cmath>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"

namespace procam::vision::autodiff {

inline constexpr int kIntrinsics = 9;
inline constexpr int kPoseParams = 6;
using Intrinsics = std::array<double, kIntrinsics>;
using PoseParams = std::array<double, kPoseParams>;

inline Intrinsics packIntrinsics(const CameraModel& m) {
  return {m.fx(), m.fy(), m.cx(), m.cy(), m.dist[0], m.dist[1], m.dist[2], m.dist[3], m.dist[4]};
}
// `base` with its focal lengths, principal point and first five coefficients replaced (any
// further coefficients of a rational model are kept).
inline CameraModel unpackIntrinsics(const CameraModel& base, const double* v) {
  CameraModel m = base;
  m.K = cv::Matx33d(v[0], 0, v[2], 0, v[1], v[3], 0, 0, 1);
  for (int i = 0; i < 5; ++i) m.dist[i] = v[4 + i];
  m.dist_count = std::max(m.dist_count, 5);
  return m;
}
inline PoseParams packPose(const Pose& p) {
  const cv::Vec3d r = p.rodrigues();
  return {r[0], r[1], r[2], p.T[0], p.T[1], p.T[2]};
}
inline Pose unpackPose(const double* v) {
  return Pose::fromRodrigues({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
}
inline Pose unpackPose(const PoseParams& v) {
  return unpackPose(v.data());
}
inline CameraModel unpackIntrinsics(const CameraModel& base, const Intrinsics& v) {
  return unpackIntrinsics(base, v.data());
}

// The plain value of a scalar (a Jet's value part).
inline double value(double x) {
  return x;
}
template <typename T, int N>
double value(const ceres::Jet<T, N>& x) {
  return x.a;
}

// OpenCV's distortion of normalised coordinates (camera_model.cpp's distortWithJacobian).
template <typename T>
void distort(const T* intr, const double* rational, const T& x, const T& y, T& xd, T& yd) {
  const T& k1 = intr[4];
  const T& k2 = intr[5];
  const T& p1 = intr[6];
  const T& p2 = intr[7];
  const T& k3 = intr[8];
  const T r2 = x * x + y * y;
  T kr = T(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
  if (rational) kr /= T(1) + r2 * (rational[0] + r2 * (rational[1] + r2 * rational[2]));
  xd = x * kr + T(2) * p1 * x * y + p2 * (r2 + T(2) * x * x);
  yd = y * kr + p1 * (r2 + T(2) * y * y) + T(2) * p2 * x * y;
}

// A point in the device frame to its pixel. False when the point is not in front.
template <typename T>
bool project(const T* intr, const double* rational, const T* X, T* pixel) {
  if (!(value(X[2]) > 0)) return false;
  T xd, yd;
  distort(intr, rational, X[0] / X[2], X[1] / X[2], xd, yd);
  pixel[0] = intr[0] * xd + intr[2];
  pixel[1] = intr[1] * yd + intr[3];
  return true;
}

// A pixel to its ray (x, y, 1), distortion removed. The value comes from CameraModel's Newton
// solve at the plain parameters; one Newton step taken again in T from that solution carries the
// derivatives of the implicit function (x solves distort(x) = normalised pixel), exactly.
template <typename T>
bool ray(const T* intr, const double* rational, const CameraModel& base, cv::Point2d pixel,
         T* out) {
  double plain[kIntrinsics];
  for (int i = 0; i < kIntrinsics; ++i) plain[i] = value(intr[i]);
  const cv::Point2d n0 = unpackIntrinsics(base, plain).pixelToNormalized(pixel);
  if (!std::isfinite(n0.x) || !std::isfinite(n0.y)) return false;
  // The 2x2 Jacobian of the distortion at the solution, from a two-part Jet.
  using J2 = ceres::Jet<double, 2>;
  J2 pi[kIntrinsics];
  for (int i = 0; i < kIntrinsics; ++i) pi[i] = J2(plain[i]);
  J2 jx, jy;
  distort(pi, rational, J2(n0.x, 0), J2(n0.y, 1), jx, jy);
  const double a = jx.v[0], b = jx.v[1], c = jy.v[0], d = jy.v[1];
  const double det = a * d - b * c;
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return false;
  const T mx = (T(pixel.x) - intr[2]) / intr[0];
  const T my = (T(pixel.y) - intr[3]) / intr[1];
  T xd, yd;
  distort(intr, rational, T(n0.x), T(n0.y), xd, yd);
  const T ex = xd - mx, ey = yd - my;
  out[0] = T(n0.x) - (d * ex - b * ey) / det;
  out[1] = T(n0.y) - (a * ey - c * ex) / det;
  out[2] = T(1);
  return true;
}

// X_b = R X_a + T for a pose block.
template <typename T, typename P>
void transform(const T* pose, const P* X, T* out) {
  const T x[3] = {T(X[0]), T(X[1]), T(X[2])};
  ceres::AngleAxisRotatePoint(pose, x, out);
  for (int i = 0; i < 3; ++i) out[i] += pose[3 + i];
}

// X_a = R^T (X_b - T): the pose's inverse applied.
template <typename T>
void transformInverse(const T* pose, const T* X, T* out) {
  const T minus[3] = {-pose[0], -pose[1], -pose[2]};
  const T d[3] = {X[0] - pose[3], X[1] - pose[4], X[2] - pose[5]};
  ceres::AngleAxisRotatePoint(minus, d, out);
}

// Where the ray origin + t dir meets the plane z = 0 of a board whose pose (board -> this frame)
// is given. False when the ray runs along the plane.
template <typename T>
bool hitBoard(const T* board_pose, const T* origin, const T* dir, T* out) {
  const T ez[3] = {T(0), T(0), T(1)};
  T n[3];
  ceres::AngleAxisRotatePoint(board_pose, ez, n);
  const T along = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
  if (!(std::abs(value(along)) > 1e-12)) return false;
  const T t = (n[0] * (board_pose[3] - origin[0]) + n[1] * (board_pose[4] - origin[1]) +
               n[2] * (board_pose[5] - origin[2])) /
              along;
  for (int i = 0; i < 3; ++i) out[i] = origin[i] + t * dir[i];
  return true;
}

}  // namespace procam::vision::autodiff
