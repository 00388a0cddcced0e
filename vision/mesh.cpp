#include "vision/mesh.hpp"

#include <cmath>

namespace procam::vision {

PointCloud cloudFromPointMap(const cv::Mat& points, std::vector<std::int32_t>* pixels) {
  PointCloud cloud;
  if (pixels) pixels->clear();
  if (points.empty() || points.type() != CV_32FC3) return cloud;
  for (int y = 0; y < points.rows; ++y) {
    const auto* row = points.ptr<cv::Vec3f>(y);
    for (int x = 0; x < points.cols; ++x) {
      const cv::Vec3f& p = row[x];
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
      cloud.points.push_back(p);
      if (pixels) pixels->push_back(y * points.cols + x);
    }
  }
  return cloud;
}

void transformCloud(PointCloud& cloud, const cv::Matx33d& R, const cv::Vec3d& T) {
  const cv::Matx33f Rf(R);
  const cv::Vec3f Tf(T);
  for (auto& p : cloud.points) p = Rf * p + Tf;
  for (auto& n : cloud.normals) n = Rf * n;
}

}  // namespace procam::vision
