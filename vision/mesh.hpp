#pragma once
// Point clouds and triangle meshes of the display-surface model, in millimetres. Kept as plain
// arrays so they go to the renderer, to files and to other tools without conversion.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::vision {

// An unorganised cloud. Optional channels are either empty or exactly one entry per point.
struct PointCloud {
  std::vector<cv::Vec3f> points;
  std::vector<cv::Vec3f> normals;  // unit length (or empty)
  std::vector<float> reflectance;  // relative albedo, 1 = the white reference (or empty)

  std::size_t size() const { return points.size(); }
  bool hasNormals() const { return !normals.empty() && normals.size() == points.size(); }
  bool hasReflectance() const {
    return !reflectance.empty() && reflectance.size() == points.size();
  }
};

struct TriangleMesh {
  std::vector<cv::Vec3f> vertices;
  std::vector<cv::Vec3i> faces;    // counter-clockwise seen from the camera that measured it
  std::vector<float> reflectance;  // per vertex (or empty)
  // Per vertex, the organised-map pixel it came from (y * width + x), or empty when the mesh has
  // no organised origin. Lets deviation be measured against the map it was built from.
  std::vector<std::int32_t> pixel;

  bool hasReflectance() const {
    return !reflectance.empty() && reflectance.size() == vertices.size();
  }
};

// Valid (finite) points of a CV_32FC3 organised map, in row-major order; `pixels` (optional)
// receives each point's index y * width + x.
PointCloud cloudFromPointMap(const cv::Mat& points, std::vector<std::int32_t>* pixels = nullptr);

// Every point moved by X' = R X + T (normals rotated).
void transformCloud(PointCloud& cloud, const cv::Matx33d& R, const cv::Vec3d& T);

}  // namespace procam::vision
