#pragma once
// Whether a 3-D point is a point: maps of points mark the pixels without one with NaN.
#include <cmath>

#include <opencv2/core.hpp>

namespace procam::vision {

inline bool isFinitePoint(const cv::Vec3f& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

}  // namespace procam::vision
