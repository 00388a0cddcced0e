#pragma once
// Synthetic office scenes with exact geometry for the surface-model tests: bounded planes (walls,
// desk, the seed's board leaning against the wall), boxes and spheres, ray-cast into organised
// point maps and projector code maps of pinhole cameras. World units are millimetres.
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/mesh.hpp"

namespace procam::test {

struct Rect {
  cv::Vec3d centre, u, v;  // u, v: orthonormal in-plane axes
  double half_u = 0, half_v = 0;
};
struct Sphere {
  cv::Vec3d centre;
  double radius = 0;
};

struct Scene {
  std::vector<Rect> rects;
  std::vector<Sphere> spheres;

  // Nearest hit distance along a unit ray, if any; `label` gets what was hit (see renderPointMap).
  std::optional<double> intersect(const cv::Vec3d& origin, const cv::Vec3d& dir,
                                  int* label = nullptr) const;
  void addBox(const cv::Vec3d& centre, const cv::Vec3d& half_size);  // axis-aligned
};

// Camera 0 sits at the world origin looking along +z (y down): wall at z = 2500, desk top at
// y = 600 from z = 1300 to the wall.
Scene wallScene();  // just the wall
// Wall (rect 0), desk (1), board (front 2, edges 3-5) when asked, a box (6 rects), a sphere.
Scene officeScene(bool with_board = true, double board_shift_mm = 0);

vision::CameraModel testCamera(int width = 320, int height = 240, double f = 400);

// world -> camera pose; sigma_mm noise along each ray (seeded). NaN where nothing is hit.
// labels (optional): CV_32S, the rect index hit, 1000 + sphere index, -1 for nothing.
cv::Mat renderPointMap(const Scene& scene, const vision::CameraModel& cam,
                       const vision::Pose& world_to_cam, double sigma_mm = 0,
                       std::uint64_t seed = 1, cv::Mat* labels = nullptr);

// Projector column/row (CV_32F, NaN where the projector does not light the point the camera sees)
// plus the camera's point map of the same pixels.
struct CodeView {
  cv::Mat col, row, points;
};
CodeView renderCodes(const Scene& scene, const vision::CameraModel& cam,
                     const vision::Pose& world_to_cam, const vision::CameraModel& proj,
                     const vision::Pose& world_to_proj, double sigma_mm = 0,
                     double code_sigma_px = 0, std::uint64_t seed = 1);

// A pose looking from `eye` towards `target` (camera y axis close to world +y).
vision::Pose lookAt(const cv::Vec3d& eye, const cv::Vec3d& target);

// The two point maps docs/surface_model.md publishes simplification figures for, shared by
// vision_simplify_bench (the times) and vision_simplify_test (the results): a 640x480 camera
// 2.5 m from a wall seen at 20 degrees, and the office scene, both with 0.1 mm depth noise.
const cv::Mat& figureWallMap();
const cv::Mat& figureOfficeMap();

// The registration case docs/surface_model.md publishes ICP figures for, shared by
// vision_registration_bench (the times) and vision_registration_test (the results): two 320x240
// cameras' point maps of the office (0.2 mm noise), B's normals estimated, the true A -> B pose
// and a start 2 cm and 2 degrees off it.
struct FigureRegistrationCase {
  vision::PointCloud a, b;
  vision::Pose truth, start;
};
const FigureRegistrationCase& figureRegistrationCase();

}  // namespace procam::test

namespace procam::test {
// The camera image of a projector texture (CV_8U, nearest projector pixel) on the scene, times
// `albedo`, plus `ambient` and Gaussian noise (grey levels). Unlit pixels see only the ambient.
cv::Mat renderTextureImage(const Scene& scene, const vision::CameraModel& cam,
                           const vision::Pose& world_to_cam, const vision::CameraModel& proj,
                           const vision::Pose& world_to_proj, const cv::Mat& texture, double albedo,
                           double ambient, double noise, std::uint64_t seed);
}  // namespace procam::test
