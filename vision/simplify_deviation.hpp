#pragma once
// How far the points of an organised map lie from a mesh built over it. Every triangle whose
// vertices carry map pixels (TriangleMesh::pixel) covers the pixels inside it in the map's image
// grid; a point's deviation is its Euclidean distance to the nearest covering triangle. That is an
// upper bound on its distance to the mesh, so a maximum taken here is a guarantee, not an estimate.
#include <cstddef>
#include <cstdint>
#include <functional>

#include <opencv2/core.hpp>

#include "vision/mesh.hpp"

namespace procam::vision {

struct DeviationReport {
  std::size_t points = 0;   // valid points of the map
  std::size_t covered = 0;  // ... inside at least one triangle
  double max_mm = 0;        // over covered points
  double rms_mm = 0;
  cv::Mat per_pixel;  // CV_32F mm; NaN where invalid or uncovered
};

// Closest distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
double pointTriangleDistance(const cv::Vec3d& p, const cv::Vec3d& a, const cv::Vec3d& b,
                             const cv::Vec3d& c);

// Calls fn(x, y) for every integer grid point inside or on the triangle with these image
// corners (pixel coordinates); degenerate triangles visit nothing.
void rasterTriangle(cv::Point a, cv::Point b, cv::Point c, const std::function<void(int, int)>& fn);

// points: the CV_32FC3 map the mesh was built from; mesh.pixel must be filled.
DeviationReport measureDeviation(const cv::Mat& points, const TriangleMesh& mesh);

// A colour picture of per_pixel: blue 0 through red at epsilon, white above it, black uncovered.
cv::Mat deviationHeatMap(const cv::Mat& per_pixel, double epsilon_mm);

}  // namespace procam::vision
