#pragma once
// Exact triangulation of decoded structured light, in double precision: the reference the
// per-pixel table (triangulation_table.hpp) is tested against, and the path for a few points.
//
// Points are in the camera frame (mm). A camera pixel is a known position on the camera's grid,
// while the decoded projector coordinate carries the measurement noise, so every result lies on
// the camera pixel's ray: ray-plane intersects that ray with the set of points the projector sends
// to the decoded column (or row); ray-ray returns the point of the camera ray closest to the
// projector ray, and the gap between the two rays as a quality measure.
#include <optional>

#include "vision/camera_model.hpp"

namespace procam::vision {

enum class TriangulationAxis {
  kColumns,  // ray-plane with the decoded projector column
  kRows,     // ray-plane with the decoded projector row
  kBoth,     // ray-ray with column and row
};

struct RayRayPoint {
  cv::Vec3d X;        // on the camera ray, camera frame
  double gap_mm = 0;  // shortest distance between camera ray and projector ray
};

class Triangulator {
 public:
  explicit Triangulator(const ProCamRig& rig);

  // With projector distortion the set of points sent to one column is curved, not a plane: the
  // depth along the camera ray is found by Newton's method on the distorted projection, so the
  // result is exact for any lens. nullopt where the ray misses (parallel, behind either device).
  std::optional<cv::Vec3d> rayPlane(cv::Point2d cam_px, double proj_coord,
                                    TriangulationAxis axis) const;
  std::optional<RayRayPoint> rayRay(cv::Point2d cam_px, cv::Point2d proj_px) const;

  const ProCamRig& rig() const { return rig_; }

 private:
  ProCamRig rig_;
  cv::Vec3d proj_centre_cam_;  // projector centre in the camera frame
};

}  // namespace procam::vision
