#pragma once
// Ray-primitive intersections in a primitive's own frame (internal to the scene). Inline because
// they are the inner loop of every capture that has to re-cast rays. Each returns the nearest
// t in (t_min, t_max) and the outward normal there (the scene flips it toward the ray).
#include <cmath>

#include <opencv2/core.hpp>

namespace procam::hw::sim::shapes {

// A parallelogram corner + s u + w v, s, w in [0, 1], with unit normal n; uv = (s, w).
inline bool quad(const cv::Vec3d& o, const cv::Vec3d& d, const cv::Vec3d& corner,
                 const cv::Vec3d& n, const cv::Vec3d& u, const cv::Vec3d& v, double t_min,
                 double t_max, double& t, cv::Vec2d& uv) {
  const double denom = d.dot(n);
  if (std::abs(denom) < 1e-12) return false;
  const double tt = (corner - o).dot(n) / denom;
  if (!(tt > t_min && tt < t_max)) return false;
  const cv::Vec3d rel = o + tt * d - corner;
  // Solve rel = s u + w v in the plane (2x2 Gram system): exact for skewed quads too.
  const double uu = u.dot(u), uv_ = u.dot(v), vv = v.dot(v);
  const double ru = rel.dot(u), rv = rel.dot(v);
  const double det = uu * vv - uv_ * uv_;
  const double s = (ru * vv - rv * uv_) / det;
  const double w = (rv * uu - ru * uv_) / det;
  if (s < 0 || s > 1 || w < 0 || w > 1) return false;
  t = tt;
  uv = {s, w};
  return true;
}

// Slab method (Kay & Kajiya 1986). Returns entry (or exit when starting inside) distance.
inline bool box(const cv::Vec3d& o, const cv::Vec3d& d, const cv::Vec3d& lo, const cv::Vec3d& hi,
                double t_min, double t_max, double& t, cv::Vec3d& normal) {
  double t0 = -1e300, t1 = 1e300;
  int axis0 = 0, axis1 = 0;
  double sign0 = -1, sign1 = 1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    double sa = -1, sb = 1;  // outward normal sign of the face at ta, tb
    if (ta > tb) {
      std::swap(ta, tb);
      std::swap(sa, sb);
    }
    if (ta > t0) {
      t0 = ta;
      axis0 = a;
      sign0 = sa;
    }
    if (tb < t1) {
      t1 = tb;
      axis1 = a;
      sign1 = sb;
    }
    if (t0 > t1) return false;
  }
  if (t0 > t_min && t0 < t_max) {
    t = t0;
    normal = {0, 0, 0};
    normal[axis0] = sign0;
    return true;
  }
  if (t1 > t_min && t1 < t_max) {
    t = t1;
    normal = {0, 0, 0};
    normal[axis1] = sign1;
    return true;
  }
  return false;
}

// A capped cylinder with its axis along +z from `base` for `height`.
inline bool cylinder(const cv::Vec3d& o, const cv::Vec3d& d, const cv::Vec3d& base, double r,
                     double h, double t_min, double t_max, double& t, cv::Vec3d& normal) {
  bool found = false;
  const double ox = o[0] - base[0], oy = o[1] - base[1];
  const double a = d[0] * d[0] + d[1] * d[1];
  if (a > 1e-15) {
    const double b = ox * d[0] + oy * d[1];
    const double c = ox * ox + oy * oy - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      for (double tt : {(-b - sq) / a, (-b + sq) / a}) {
        if (!(tt > t_min && tt < t_max)) continue;
        const double z = o[2] + tt * d[2] - base[2];
        if (z < 0 || z > h) continue;
        t_max = tt;
        t = tt;
        normal = {(ox + tt * d[0]) / r, (oy + tt * d[1]) / r, 0};
        found = true;
        break;
      }
    }
  }
  if (std::abs(d[2]) > 1e-15) {
    for (double cap : {0.0, h}) {
      const double tt = (base[2] + cap - o[2]) / d[2];
      if (!(tt > t_min && tt < t_max)) continue;
      const double x = ox + tt * d[0], y = oy + tt * d[1];
      if (x * x + y * y > r * r) continue;
      t_max = tt;
      t = tt;
      normal = {0, 0, cap == 0.0 ? -1.0 : 1.0};
      found = true;
    }
  }
  return found;
}

inline bool sphere(const cv::Vec3d& o, const cv::Vec3d& d, const cv::Vec3d& centre, double r,
                   double t_min, double t_max, double& t, cv::Vec3d& normal) {
  const cv::Vec3d oc = o - centre;
  const double b = oc.dot(d);  // d is unit length
  const double c = oc.dot(oc) - r * r;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  for (double tt : {-b - sq, -b + sq})
    if (tt > t_min && tt < t_max) {
      t = tt;
      normal = (oc + tt * d) / r;
      return true;
    }
  return false;
}

}  // namespace procam::hw::sim::shapes
