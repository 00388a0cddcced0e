#pragma once
// Local tangent planes of an organised point map: at every pixel a plane fitted (principal
// component analysis) to the neighbours on the same surface, giving the normal and the "surface
// variation" curvature of Pauly, Gross & Kobbelt (2002): lambda0 / (lambda0 + lambda1 + lambda2),
// 0 on a plane, up to 1/3 for isotropic scatter. Used by simplification (its curvature pass),
// point-to-plane ICP and reflectance (incidence angle).
#include <cmath>

#include <opencv2/core.hpp>

namespace procam::vision {

// Median angle (radians) between the rays of horizontally and vertically adjacent valid pixels:
// the camera's angular pixel pitch, measured from the map itself (independent of surface slant,
// since a point's ray direction does not depend on its depth). NaN when no two neighbours are
// valid.
double estimatePixelPitch(const cv::Mat& points);

// Two neighbouring points belong to one surface when they are no further apart than `factor`
// times the pixel footprint at their range. A surface seen at incidence theta spreads neighbours
// by 1/cos(theta), so factor 4 keeps surfaces up to about 75 degrees connected and separates
// steps deeper than about 4 footprints (13 mm at 2 m for a 640-pixel camera with a 60 degree
// field).
inline bool sameSurface(const cv::Vec3f& a, const cv::Vec3f& b, double pitch_rad, double factor) {
  const cv::Vec3f d = a - b;
  const double range = std::min(cv::norm(a), cv::norm(b));
  return d.dot(d) <= std::pow(factor * pitch_rad * range, 2);
}

struct LocalPlaneOptions {
  int radius_px = 2;                  // window (2 r + 1)^2
  double discontinuity_factor = 4.0;  // see sameSurface
  int min_neighbours = 6;             // fewer on the same surface: no plane (NaN)
};

struct LocalPlanes {
  cv::Mat normals;    // CV_32FC3, unit, facing the camera; NaN where no plane
  cv::Mat curvature;  // CV_32F surface variation; NaN where no plane
  double pitch_rad = 0;
};

// points: CV_32FC3 organised map (camera frame), NaN invalid. An empty or wrong-typed map gives
// empty results.
LocalPlanes fitLocalPlanes(const cv::Mat& points, const LocalPlaneOptions& options = {});

// Eigen decomposition of a symmetric 3x3 matrix: eigenvalues ascending, and the unit eigenvector
// of the smallest. Closed form (trigonometric solution of the characteristic cubic), so the
// per-pixel fit stays cheap.
void symmetricEigen3(const cv::Matx33d& C, cv::Vec3d& eigenvalues, cv::Vec3d& smallest_vector);

}  // namespace procam::vision
