#include "vision/triangulation.hpp"

#include <cmath>

namespace procam::vision {

Triangulator::Triangulator(const ProCamRig& rig)
    : rig_(rig), proj_centre_cam_(rig.cam_to_proj.centreOfTarget()) {}

std::optional<cv::Vec3d> Triangulator::rayPlane(cv::Point2d cam_px, double c,
                                                TriangulationAxis axis) const {
  if (axis == TriangulationAxis::kBoth || !std::isfinite(c)) return std::nullopt;
  const cv::Vec3d r = rig_.camera.ray(cam_px);
  if (!std::isfinite(r[0])) return std::nullopt;
  const int k = axis == TriangulationAxis::kColumns ? 0 : 1;
  const cv::Matx33d& R = rig_.cam_to_proj.R;
  const cv::Vec3d& T = rig_.cam_to_proj.T;
  const cv::Vec3d a = R * r;  // ray direction in the projector frame
  // Projected coordinate (distorted, pixels) of the camera-ray point at depth t.
  auto coord = [&](double t) {
    const cv::Vec3d p = t * a + T;
    if (!(p[2] > 0)) return std::numeric_limits<double>::quiet_NaN();
    const cv::Point2d px = rig_.projector.normalizedToPixel({p[0] / p[2], p[1] / p[2]});
    return k == 0 ? px.x : px.y;
  };
  // Start from the undistorted plane through the projector centre (exact without distortion).
  const double f = rig_.projector.K(k, k), cc = rig_.projector.K(k, 2);
  const double n = (c - cc) / f;
  const double den = a[k] - n * a[2];
  if (std::abs(den) < 1e-12) return std::nullopt;
  double t = (n * T[2] - T[k]) / den;
  if (rig_.projector.hasDistortion()) {
    for (int it = 0; it < 50; ++it) {
      const double h = 1e-6 * std::max(1.0, std::abs(t));
      const double e = coord(t) - c;
      const double d = (coord(t + h) - coord(t - h)) / (2 * h);
      if (!std::isfinite(e) || !std::isfinite(d) || d == 0) return std::nullopt;
      const double step = e / d;
      t -= step;
      if (std::abs(step) < 1e-11 * std::max(1.0, std::abs(t))) break;
    }
    if (!(std::abs(coord(t) - c) < 1e-6)) return std::nullopt;
  }
  if (!(t > 0) || !((t * a + T)[2] > 0)) return std::nullopt;
  return t * r;
}

std::optional<RayRayPoint> Triangulator::rayRay(cv::Point2d cam_px, cv::Point2d proj_px) const {
  const cv::Vec3d r = rig_.camera.ray(cam_px);
  const cv::Vec3d q = rig_.projector.ray(proj_px);
  if (!std::isfinite(r[0]) || !std::isfinite(q[0])) return std::nullopt;
  const cv::Vec3d d = rig_.cam_to_proj.R.t() * q;  // projector ray in the camera frame
  const cv::Vec3d& C = proj_centre_cam_;
  // Closest point of line t*r to line C + s*d: t = ((C x d).(r x d)) / |r x d|^2.
  const cv::Vec3d rxd = r.cross(d);
  const double n2 = rxd.dot(rxd);
  if (n2 < 1e-18) return std::nullopt;
  const double t = C.cross(d).dot(rxd) / n2;
  const double s = C.cross(r).dot(rxd) / n2;
  if (!(t > 0) || !(s > 0)) return std::nullopt;
  RayRayPoint out;
  out.X = t * r;
  out.gap_mm = std::abs(C.dot(rxd)) / std::sqrt(n2);
  return out;
}

}  // namespace procam::vision
